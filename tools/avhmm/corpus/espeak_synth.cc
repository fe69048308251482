#include "avhmm/corpus/espeak_synth.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cstring>

namespace avhmm::corpus {

namespace {

struct Collector {
  std::vector<short> pcm;
  std::vector<std::pair<int, std::string>> events;  // sample position, phoneme
};
Collector* g_collector = nullptr;

int synth_callback(short* wav, int count, espeak_EVENT* events) {
  if (!g_collector) return 1;
  if (wav && count > 0) g_collector->pcm.insert(g_collector->pcm.end(), wav, wav + count);
  for (espeak_EVENT* e = events; e && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    if (e->type != espeakEVENT_PHONEME) continue;
    const size_t n = strnlen(e->id.string, sizeof(e->id.string));
    g_collector->events.emplace_back(e->sample, std::string(e->id.string, n));
  }
  return 0;
}

int initialise() {
  static int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                      espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
  if (rate > 0) espeak_SetSynthCallback(synth_callback);
  return rate;
}

}  // namespace

std::string espeak_version() {
  const char* path = nullptr;
  const char* version = espeak_Info(&path);
  return version ? version : "unknown";
}

Result<EspeakSpeech> espeak_synthesize(const std::string& text, const EspeakVoice& voice) {
  const int rate = initialise();
  if (rate <= 0) return Status::Error("espeak-ng: initialisation failed (is espeak-ng-data installed?)");
  if (espeak_SetVoiceByName(voice.name.c_str()) != EE_OK)
    return Status::Error("espeak-ng: unknown voice \"" + voice.name + "\" (try es, es-419, es-419+f3)");
  espeak_SetParameter(espeakRATE, std::clamp(voice.rate_wpm, 80, 450), 0);
  espeak_SetParameter(espeakPITCH, std::clamp(voice.pitch, 0, 100), 0);
  espeak_SetParameter(espeakRANGE, std::clamp(voice.range, 0, 100), 0);
  Collector collector;
  g_collector = &collector;
  const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8,
                                        nullptr, nullptr);
  // AUDIO_OUTPUT_SYNCHRONOUS: espeak_Synth returns when all audio went through the callback.
  // No espeak_Synchronize(): in espeak-ng 1.51 it can wait forever on the event thread.
  g_collector = nullptr;
  if (err != EE_OK) return Status::Error("espeak-ng: synthesis of \"" + text + "\" failed");
  if (collector.pcm.empty()) return Status::Error("espeak-ng: no audio for \"" + text + "\"");
  EspeakSpeech speech;
  speech.sample_rate_hz = rate;
  speech.samples.reserve(collector.pcm.size());
  for (short s : collector.pcm) speech.samples.push_back(static_cast<float>(s) / 32768.0f);
  const double total_s = static_cast<double>(collector.pcm.size()) / rate;
  for (size_t i = 0; i < collector.events.size(); ++i) {
    PhoneSegment p;
    p.phone = collector.events[i].second;
    p.start_s = collector.events[i].first / static_cast<double>(rate);
    p.end_s = i + 1 < collector.events.size() ? collector.events[i + 1].first / static_cast<double>(rate) : total_s;
    if (p.end_s > p.start_s) speech.phones.push_back(p);
  }
  if (speech.phones.empty()) return Status::Error("espeak-ng: no phoneme events for \"" + text + "\"");
  return speech;
}

}  // namespace avhmm::corpus
