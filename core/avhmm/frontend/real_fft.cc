#include "avhmm/frontend/real_fft.h"

#include <vector>

#include <unsupported/Eigen/FFT>

namespace avhmm {

struct RealFft::Impl {
  Eigen::FFT<double> fft;
};

RealFft::RealFft(int n) : n_(n), impl_(std::make_unique<Impl>()) {
  impl_->fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> zeros(n, 0.0);
  std::vector<std::complex<double>> bins(n / 2 + 1);
  impl_->fft.fwd(bins.data(), zeros.data(), n);  // kissfft makes and caches its plan here
}

RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

void RealFft::forward(const double* in, std::complex<double>* out) { impl_->fft.fwd(out, in, n_); }

}  // namespace avhmm
