// The real-input FFT of the MFCC front end: a thin wrapper around Eigen's FFT module
// (kissfft, header-only, builds for wasm), kept in its own translation unit so that it alone
// is compiled with -ffast-math (core/CMakeLists.txt): std::complex products otherwise carry
// NaN/Inf recovery code that makes the whole MFCC ~2.7x slower in wasm. Its inputs are
// always finite (the wrappers reject NaN/Inf samples), and one binary always computes the
// same bits, so streaming and offline still agree exactly.
#pragma once

#include <memory>

namespace avhmm {

class RealFft {
 public:
  // n even. Builds the plan now, so forward() does not allocate.
  explicit RealFft(int n);
  ~RealFft();
  RealFft(RealFft&&) noexcept;
  RealFft& operator=(RealFft&&) noexcept;

  int size() const { return n_; }
  // in: [n] real samples; out: [n/2 + 1] magnitudes |X_k| of X_k = Σ_m in[m] exp(−2πi km/n)
  // (computed here, where the sqrt loop vectorises).
  void magnitudes(const double* in, double* out);

 private:
  struct Impl;
  int n_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avhmm
