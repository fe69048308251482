// Doubling the sample rate of band-limited input, for a front end whose filterbank reaches
// above the input's Nyquist frequency (8 kHz telephone audio under a model whose top mel edge
// is 5512.5 Hz; MfccOptions::accept_band_limited_input). Read at twice its rate, the signal
// leaves the filters above its old Nyquist frequency what a band-limited channel at the higher
// rate leaves them (the analysis window's leakage of the band below, which follows the level),
// as the telephone band at 16 kHz does; read at its own rate they would see nothing and sit at
// the floor whatever is said. The filters then mean what they mean for full-band input.
//
// Interpolation with the windowed-sinc kernel of bandlimited_resampling.h (cutoff f of the
// input's Nyquist frequency, Z zero crossings), as a two-phase FIR over the input x_k
// (x_k = 0 outside 0..N−1):
//   y_{2m+p} = Σ_k x_k g_p[m − k],   g_p[d] = f · h(f · (d + p/2)),   p ∈ {0, 1},  |d| ≤ D
// N input samples give 2N output samples. Streaming: output pair m needs x up to m + D, so the
// stream runs D input samples behind (D = ⌈Z/f⌉); finish() treats the rest as silence. The
// offline function is the stream run over the whole signal, so both give the same numbers.
#pragma once

#include <cstddef>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

struct RateDoublerOptions {
  double cutoff = 0.9;     // f: pass below 0.9 × the input's Nyquist frequency, so no image reaches it
  int zero_crossings = 32;  // Z: the transition band ~0.1 of Nyquist wide, a delay of 4.5 ms at 8 kHz
};

class RateDoubler {
 public:
  // Fails naming the field: cutoff not in (0, 1], zero crossings not in 1..256.
  static Result<RateDoubler> Create(const RateDoublerOptions& options = {});

  // Appends to `out` the output samples x [n] completes (2 per input sample after the first D).
  void push(const float* x, size_t n, std::vector<float>& out);
  // The end of the signal: appends the remaining output (2N in all), then starts a new signal.
  void finish(std::vector<float>& out);
  void reset();

  int delay_input_samples() const { return half_width_; }  // D

 private:
  RateDoubler() = default;
  void emit(std::vector<float>& out);  // output pair next_ from history_

  int half_width_ = 0;                          // D
  std::vector<double> taps_[2];                 // g_p[d], d = −D..D at index d + D
  std::vector<double> history_;                 // x_{next_ − D} .. x_{next_ + D} (the newest last)
  long long next_ = 0;                          // the next output pair m
  long long received_ = 0;                      // input samples so far
  long long pushed_ = 0;                        // those and the silence finish() adds
};

// The whole signal at twice its rate: 2n samples, the stream's numbers.
Result<std::vector<float>> double_rate(const float* x, size_t n, const RateDoublerOptions& options = {});

}  // namespace avhmm
