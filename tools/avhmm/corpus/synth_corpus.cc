#include "avhmm/corpus/synth_corpus.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "avhmm/common/random.h"
#include "avhmm/corpus/articulatory_model.h"
#include "avhmm/corpus/espeak_synth.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/audio_file.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

constexpr const char* kDigits[] = {"cero", "uno", "dos", "tres", "cuatro", "cinco", "seis", "siete", "ocho", "nueve"};

// A well-mixed 64-bit seed per (corpus seed, stream, index), so that every utterance and
// speaker draws its own numbers whatever the others do (SplitMix64 finaliser).
std::uint64_t mix(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + index + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct Speaker {
  std::string id;
  EspeakVoice voice;
  FaceGeometry face;
};

// Balanced male/female: even speakers use espeak-ng's male variants m1…m7, odd ones f1…f5,
// each with its own pitch and rate, so 25 speakers give 25 different voices.
Speaker make_speaker(const SynthOptions& o, int index) {
  Random random(mix(o.seed, 1, index));
  Speaker s;
  char id[16];
  std::snprintf(id, sizeof(id), "spk%02d", index);
  s.id = id;
  const bool female = index % 2 == 1;
  const int variant = female ? 1 + (index / 2) % 5 : 1 + (index / 2) % 7;
  s.voice.name = o.voice + (female ? "+f" : "+m") + std::to_string(variant);
  s.voice.pitch = static_cast<int>(std::lround(female ? random.uniform(45, 75) : random.uniform(25, 55)));
  s.voice.range = static_cast<int>(std::lround(random.uniform(35, 65)));
  s.voice.rate_wpm = static_cast<int>(std::lround(random.uniform(140, 180)));
  s.face = random_geometry(random);
  return s;
}

std::string utterance_text(Random& random, int digits) {
  std::string text;
  int order[10];
  for (int produced = 0; produced < digits;) {
    for (int i = 0; i < 10; ++i) order[i] = i;
    for (int i = 9; i > 0; --i) std::swap(order[i], order[random.below(i + 1)]);
    for (int i = 0; i < 10 && produced < digits; ++i, ++produced) text += (text.empty() ? "" : " ") + std::string(kDigits[order[i]]);
  }
  return text;
}

std::string format_lab(const std::vector<PhoneSegment>& phones) {
  std::string out;
  char line[96];
  for (const PhoneSegment& p : phones) {
    std::snprintf(line, sizeof(line), "%.6f %.6f %s\n", p.start_s, p.end_s, p.phone.c_str());
    out += line;
  }
  return out;
}

// A slow, small similarity head motion (rotation about the nose tip, shift, scale) plus
// tracking noise, applied to rendered faces [T, P·2].
void move_and_track(Eigen::MatrixXd& faces, const std::vector<double>& times, Random& random) {
  double amp[7], freq[7], phase[7];
  for (int k = 0; k < 7; ++k) {
    amp[k] = random.uniform(0.5, 1.0);
    freq[k] = random.uniform(0.1, 0.6);
    phase[k] = random.uniform(0, 2 * 3.14159265358979);
  }
  const auto wave = [&](int k, double t) { return amp[k] * std::sin(2 * 3.14159265358979 * freq[k] * t + phase[k]); };
  const Eigen::Index marks = faces.cols() / 2;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const double t = times[f];
    const double angle = 0.012 * (wave(0, t) + wave(1, t));  // ≈ ±1.4°
    const double scale = 1 + 0.008 * wave(2, t);
    const double dx = 0.8 * (wave(3, t) + wave(4, t)), dy = 0.8 * (wave(5, t) + wave(6, t));
    const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
    for (Eigen::Index m = 0; m < marks; ++m) {
      const double x = faces(f, m), y = faces(f, marks + m);
      faces(f, m) = c * x - s * y + dx + 0.15 * random.normal();
      faces(f, marks + m) = s * x + c * y + dy + 0.15 * random.normal();
    }
  }
}

}  // namespace

Status synthesize_corpus(const std::string& out, bool overwrite, const SynthOptions& o, ImportReport* report) {
  if (o.utterances < 1 || o.utterances > 100000) return Status::Error("--utterances " + std::to_string(o.utterances) + " is not in 1..100000");
  if (o.speakers < 1 || o.speakers > 1000) return Status::Error("--speakers " + std::to_string(o.speakers) + " is not in 1..1000");
  if (o.digits_per_utterance < 1 || o.digits_per_utterance > 100)
    return Status::Error("--digits " + std::to_string(o.digits_per_utterance) + " is not in 1..100");
  std::vector<Speaker> speakers;
  for (int i = 0; i < o.speakers; ++i) speakers.push_back(make_speaker(o, i));

  CorpusInfo info;
  info.name = o.audio_only ? "synth_digits_es_audio" : "synth_digits_es";
  info.frame_rate_hz = o.frame_rate_hz;
  info.audio_only = o.audio_only;
  if (!o.audio_only) {
    info.marks = synth_layout();
    info.units = "mm";
    for (const auto& [mark, fp] : synth_feature_points()) info.feature_points[mark] = fp;
    info.reference_marks = synth_reference_marks();
    info.head_motion = HeadMotion::kSimilarity;
    info.neutral.method = NeutralMethod::kUtteranceFrames;
  }
  info.source = "Synthesised by `avhmm corpus synth --seed " + std::to_string(o.seed) + " --utterances " +
                std::to_string(o.utterances) + " --speakers " + std::to_string(o.speakers) + " --voice " + o.voice +
                (o.audio_only ? " --audio-only" : "") + "`: Spanish digit strings spoken by espeak-ng " +
                espeak_version() + ", resampled to " + std::to_string(static_cast<int>(o.sample_rate_hz)) +
                " Hz" + (o.audio_only ? "" : "; marks from docs/articulatory_model.md at " +
                                                 std::to_string(static_cast<int>(o.frame_rate_hz)) + " fps") +
                ". ID.phones.lab: espeak-ng's phone timing (seconds).";
  info.licence = "Generated data with no third-party content (espeak-ng, GPLv3, produced the audio).";

  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  ImportReport local;
  for (int u = 0; u < o.utterances; ++u) {
    const Speaker& speaker = speakers[u % o.speakers];
    Random random(mix(o.seed, 2, u));
    UtteranceInfo ui;
    char id[32];
    std::snprintf(id, sizeof(id), "%s_u%04d", speaker.id.c_str(), u);
    ui.id = id;
    ui.speaker = speaker.id + " (" + speaker.voice.name + ", pitch " + std::to_string(speaker.voice.pitch) + ")";
    ui.text = utterance_text(random, o.digits_per_utterance);
    EspeakVoice voice = speaker.voice;
    voice.rate_wpm += static_cast<int>(std::lround(random.uniform(-5, 5)));
    auto speech = espeak_synthesize(ui.text, voice);
    if (!speech.ok()) return speech.status();
    // Pad with silence (plus faint seeded noise, so no frame is digitally silent).
    const double lead_s = 0.3 + random.uniform(0, 0.1), tail_s = 0.3;
    const double rate = speech->sample_rate_hz;
    const size_t lead = static_cast<size_t>(std::lround(lead_s * rate)), tail = static_cast<size_t>(std::lround(tail_s * rate));
    io::Audio audio;
    audio.sample_rate_hz = rate;
    audio.samples.assign(lead, 0.0f);
    audio.samples.insert(audio.samples.end(), speech->samples.begin(), speech->samples.end());
    audio.samples.insert(audio.samples.end(), tail, 0.0f);
    for (float& s : audio.samples) s += static_cast<float>(3e-4 * random.normal());
    auto resampled = io::resample(audio, o.sample_rate_hz);
    if (!resampled.ok()) return resampled.status();
    const double speech_start = lead / rate, speech_end = (lead + speech->samples.size()) / rate;
    // The leading pause lasts until espeak-ng's first phone (it starts its audio with a
    // few ms of silence of its own).
    std::vector<PhoneSegment> phones{{"_", 0.0, speech_start + speech->phones.front().start_s}};
    for (PhoneSegment p : speech->phones) {
      p.start_s += speech_start;
      p.end_s += speech_start;
      phones.push_back(p);
    }
    const double total_s = resampled->samples.size() / o.sample_rate_hz;
    phones.push_back({"_", speech_end, total_s});
    Eigen::MatrixXd faces;
    if (!o.audio_only) {
      const int frames = static_cast<int>(std::floor(total_s * o.frame_rate_hz + 1e-9));
      std::vector<double> times(frames);
      for (int f = 0; f < frames; ++f) times[f] = (f + 0.5) / o.frame_rate_hz;  // middle of the frame's span
      const Eigen::MatrixXd params = articulate(phones, times);
      faces.resize(frames, info.marks.face_size());
      for (int f = 0; f < frames; ++f) faces.row(f) = render_face(speaker.face, params.row(f).transpose()).transpose();
      move_and_track(faces, times, random);
      ui.frames = frames;
      // Neutral: frames of the padding at least 0.1 s away from the speech.
      ui.neutral_frames = frames_inside({{-1.0, speech_start - 0.1}, {speech_end + 0.1, 1e9}}, frames, o.frame_rate_hz);
      if (ui.neutral_frames.empty()) ui.neutral_frames = {0};
      local.frames += frames;
    }
    AVHMM_RETURN_IF_ERROR(writer->add(ui, *resampled, info.marks, faces, o.audio_only));
    AVHMM_RETURN_IF_ERROR(io::write_file_atomic((fs::path(writer->staging_dir()) / (ui.id + ".phones.lab")).string(),
                                                format_lab(phones)));
    info.utterances.push_back(std::move(ui));
    local.utterances++;
    if ((u + 1) % 20 == 0 || u + 1 == o.utterances)
      std::cerr << "synth: " << (u + 1) << "/" << o.utterances << " utterances\r" << std::flush;
  }
  std::cerr << "\n";
  for (const Speaker& s : speakers)
    local.notes.push_back(s.id + ": voice " + s.voice.name + ", pitch " + std::to_string(s.voice.pitch) + ", rate " +
                          std::to_string(s.voice.rate_wpm) + " wpm");
  AVHMM_RETURN_IF_ERROR(writer->finish(info));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
