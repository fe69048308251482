// Reading and writing audio files through libsndfile: WAV, FLAC, OGG… of any rate and
// channel count in; mono 16-bit PCM WAV out. Also resampling with soxr.
#pragma once

#include <string>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm::io {

struct Audio {
  std::vector<float> samples;  // mono, full scale ±1 (channels averaged)
  double sample_rate_hz = 0;
};

// Reads a whole file. Fails with the path and the reason on unreadable, unsupported,
// empty or truncated files and on non-finite samples.
Result<Audio> read_audio(const std::string& path);

// Writes mono 16-bit PCM WAV atomically; samples are clipped to ±1. Deterministic bytes.
Status write_wav(const std::string& path, const Audio& audio);

// High-quality resampling (soxr HQ); deterministic for the same input.
Result<Audio> resample(const Audio& audio, double target_rate_hz);

}  // namespace avhmm::io
