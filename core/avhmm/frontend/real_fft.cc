#include "avhmm/frontend/real_fft.h"

#include <cmath>
#include <complex>
#include <vector>

#include <unsupported/Eigen/FFT>

namespace avhmm {

struct RealFft::Impl {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> bins;
};

RealFft::RealFft(int n) : n_(n), impl_(std::make_unique<Impl>()) {
  impl_->fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> zeros(n, 0.0);
  impl_->bins.assign(n / 2 + 1, std::complex<double>());
  impl_->fft.fwd(impl_->bins.data(), zeros.data(), n);  // kissfft makes and caches its plan here
}

RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

void RealFft::magnitudes(const double* in, double* out) {
  std::complex<double>* bins = impl_->bins.data();
  impl_->fft.fwd(bins, in, n_);
  for (int k = 0; k <= n_ / 2; ++k) {
    const double re = bins[k].real(), im = bins[k].imag();
    out[k] = std::sqrt(re * re + im * im);
  }
}

}  // namespace avhmm
