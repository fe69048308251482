// Synthetic room impulse responses from a seed, for reverberant training copies and test
// mixtures: the direct path followed by an exponentially decaying diffuse tail (Polack's
// statistical model of a room's late reverberation; no image sources, no early reflections
// of their own), good enough to teach a model what a room's tail does to the cepstrum.
//
//   h[0] = 1,   h[k] = g · w_k · exp(−3 ln 10 · k / (RT60 · fs)),  k ≥ round(0.002 fs),
//   w_k white Gaussian, g such that Σ_{k>0} h[k]² = 10^(−DRR/10) (the direct-to-reverberant
//   ratio), length RT60 · fs (the tail has fallen by 60 dB there).
//
// reverberate() keeps the signal's mean square and length (the tail past the end is cut).
#pragma once

#include <cstdint>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

struct RoomOptions {
  double rt60_s = 0.5;           // reverberation time: the tail's decay to −60 dB, 0.05..3 s
  double drr_db = 0.0;           // direct-to-reverberant energy ratio, −20..30 dB
  double sample_rate_hz = 16000;  // of the signal it will be applied to
  std::uint64_t seed = 1;
};

Status validate_room_options(const RoomOptions& options);

// The response h [round(rt60_s · sample_rate_hz)], h[0] = 1.
Result<std::vector<double>> room_impulse_response(const RoomOptions& options);

// x [S] heard in that room, at x's mean square; y [S].
Result<std::vector<float>> reverberate(const std::vector<float>& x, const RoomOptions& options);

}  // namespace avhmm
