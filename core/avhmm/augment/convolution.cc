#include "avhmm/augment/convolution.h"

#include <cmath>
#include <complex>

namespace avhmm {
namespace {

using Complex = std::complex<double>;

// In-place iterative radix-2 FFT of a power-of-two length; inverse without the 1/n.
void fft(std::vector<Complex>& a, bool inverse) {
  const size_t n = a.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  const double sign = inverse ? 1.0 : -1.0;
  for (size_t len = 2; len <= n; len <<= 1) {
    const size_t half = len / 2;
    std::vector<Complex> w(half);
    for (size_t k = 0; k < half; ++k) {
      const double angle = sign * 2.0 * 3.14159265358979323846 * static_cast<double>(k) / static_cast<double>(len);
      w[k] = Complex(std::cos(angle), std::sin(angle));
    }
    for (size_t start = 0; start < n; start += len)
      for (size_t k = 0; k < half; ++k) {
        const Complex u = a[start + k];
        const Complex v = a[start + k + half] * w[k];
        a[start + k] = u + v;
        a[start + k + half] = u - v;
      }
  }
}

}  // namespace

std::vector<float> convolve(const std::vector<float>& x, const std::vector<double>& h, int origin) {
  if (x.empty() || h.empty()) return std::vector<float>(x.size(), 0.0f);
  const size_t full = x.size() + h.size() - 1;
  size_t n = 1;
  while (n < full) n <<= 1;
  std::vector<Complex> a(n), b(n);
  for (size_t i = 0; i < x.size(); ++i) a[i] = x[i];
  for (size_t i = 0; i < h.size(); ++i) b[i] = h[i];
  fft(a, false);
  fft(b, false);
  for (size_t i = 0; i < n; ++i) a[i] *= b[i];
  fft(a, true);
  std::vector<float> y(x.size());
  const double scale = 1.0 / static_cast<double>(n);
  for (size_t i = 0; i < y.size(); ++i) y[i] = static_cast<float>(a[i + static_cast<size_t>(origin)].real() * scale);
  return y;
}

}  // namespace avhmm
