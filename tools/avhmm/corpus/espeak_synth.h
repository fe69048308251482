// Speech from espeak-ng through its synchronous API, with the phone timing of its phoneme
// events (exact sample positions): the audio and the phone segmentation of one text.
#pragma once

#include <string>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm::corpus {

struct EspeakVoice {
  std::string name = "es-419";  // voice, optionally with a variant: "es-419+f3"
  int rate_wpm = 160;           // espeakRATE, 80..450
  int pitch = 50;               // espeakPITCH, 0..100
  int range = 50;               // espeakRANGE, 0..100
};

struct PhoneSegment {
  std::string phone;  // espeak-ng phoneme mnemonic ("a", "tS", "**", "_" = pause)
  double start_s = 0, end_s = 0;
};

struct EspeakSpeech {
  std::vector<float> samples;  // mono, ±1
  double sample_rate_hz = 0;   // espeak-ng's own rate (22050)
  std::vector<PhoneSegment> phones;  // contiguous, covering the speech
};

// Synthesises `text` (UTF-8). Not thread-safe (espeak-ng has global state). espeak-ng
// carries state across messages within a process: the same sequence of calls in a fresh
// process gives the same samples, but repeating a text later in the same process can come
// out a few samples different (re-initialising hangs; a priming message does not help).
Result<EspeakSpeech> espeak_synthesize(const std::string& text, const EspeakVoice& voice);

// The espeak-ng version string, e.g. "1.51".
std::string espeak_version();

}  // namespace avhmm::corpus
