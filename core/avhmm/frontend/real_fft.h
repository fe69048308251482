// The real-input FFT of the MFCC front end: magnitudes |X_k| of a power-of-two-length real
// frame. Built for the live engine's budget (at 48 kHz the front end's 4096-point FFT was
// most of the engine's CPU): the n real samples are read as n/2 complex ones
// z_j = x_2j + i·x_2j+1, transformed by a radix-4 Stockham FFT (autosorting, so no bit
// reversal; split real and imaginary arrays, so the butterflies vectorise in SSE2 and wasm
// SIMD alike), then split into the spectrum of x:
//
//   Z = FFT_{n/2}(z),   X_k = (Z_k + conj Z_{n/2−k})/2 − (i/2)·W^k·(Z_k − conj Z_{n/2−k}),
//   W = exp(−2πi/n),    k = 0 … n/2 (Z_{n/2} ≡ Z_0).
//
// Plain IEEE double arithmetic (no fast-math), twiddles from std::cos/std::sin once per plan:
// the same binary always computes the same bits, so streaming and offline agree exactly.
// Accuracy: within a few 1e-16 of the largest |X_k| (tests/unit/frontend/real_fft_test.cc
// checks 1e-13 against a long-double DFT).
#pragma once

#include <vector>

namespace avhmm {

class RealFft {
 public:
  // n a power of two >= 2 (MfccOptions validates fft_length). Builds the plan and every
  // buffer now, so magnitudes() does not allocate.
  explicit RealFft(int n);

  int size() const { return n_; }
  // in: [n] real samples; out: [num_bins] magnitudes |X_k| of X_k = Σ_m in[m] exp(−2πi km/n),
  // k = 0 … num_bins − 1. num_bins <= n/2 + 1; −1 means all n/2 + 1 (a caller that needs
  // only the low bins, as a filterbank below Nyquist does, skips the rest of the split).
  void magnitudes(const double* in, double* out, int num_bins = -1);

 private:
  // One radix-4 (or final radix-2) pass of the Stockham FFT over m = n/2 points: the length
  // of the sub-transforms it splits (len) and the stride between their elements (stride).
  struct Stage {
    int len = 0, stride = 0;
    std::vector<double> w1r, w1i, w2r, w2i, w3r, w3i;  // W_len^p, W_len^2p, W_len^3p, p < len/4
  };
  int n_ = 0;
  std::vector<Stage> stages_;
  std::vector<double> re_[2], im_[2];    // ping-pong buffers [n/2]
  std::vector<double> split_c_, split_s_;  // cos, sin of 2πk/n, k = 0 … n/2
};

}  // namespace avhmm
