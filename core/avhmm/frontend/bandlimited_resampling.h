// Band-limited interpolation of a sampled signal at arbitrary (fractional, non-uniform)
// positions: the audio side of clock-drift correction (take_corpus.h), where a take's samples
// are moved from the microphone's clock onto the camera's. A Kaiser-windowed sinc kernel,
// low-passed to `cutoff` so that reading the signal faster than it was sampled (positions
// more than one sample apart) does not alias.
//
// For input x_n, n = 0..N−1 (x_n = 0 outside: silence), output k at position p_k (input
// samples) with cutoff f (a fraction of the input's Nyquist frequency, 0 < f ≤ 1):
//   y_k = f · Σ_n x_n · h(f · (p_k − n)),   |p_k − n| < Z / f
//   h(u) = sinc(u) · I0(β √(1 − (u/Z)²)) / I0(β),   sinc(u) = sin(πu) / (πu),  |u| < Z
// Z = zero_crossings, β = kaiser_beta. h is tabulated at `table_steps` points per zero
// crossing and read linearly between them (relative error ~(π/table_steps)²/8). With f = 1 and
// integer positions y_k = x_{p_k} exactly (h(0) = 1, h(integer ≠ 0) = 0).
#pragma once

#include <cstddef>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

struct BandlimitedOptions {
  int zero_crossings = 32;    // Z: kernel half-width in zero crossings (64/f taps); a transition band ~0.1 f of Nyquist
  double kaiser_beta = 8.6;   // β: stopband ~ −90 dB
  int table_steps = 512;      // kernel samples per zero crossing
};

// Fails naming the bad value (zero crossings or table steps < 1, β not finite or < 0).
Status validate(const BandlimitedOptions& options);

// y [positions.size()] as above. Fails naming the field: a position not finite, cutoff not in
// (0, 1], and what validate(options) reports.
Result<std::vector<float>> resample_bandlimited(const float* x, std::size_t n, const std::vector<double>& positions,
                                                double cutoff, const BandlimitedOptions& options = {});

}  // namespace avhmm
