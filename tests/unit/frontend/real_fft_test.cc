// RealFft against an independent transform: the DFT summed directly in long double, on random
// frames of every power-of-two size 2 … 8192, whole spectra and low-bin prefixes.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "avhmm/frontend/real_fft.h"

namespace avhmm {
namespace {

// |X_k| = |Σ_m x_m exp(−2πi km/n)|, k = 0 … n/2, the phase reduced exactly (km mod n).
std::vector<double> dft_magnitudes(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  const long double two_pi = 6.283185307179586476925286766559L;
  std::vector<long double> c(n), s(n);
  for (int j = 0; j < n; ++j) c[j] = std::cos(two_pi * j / n), s[j] = std::sin(two_pi * j / n);
  std::vector<double> out(n / 2 + 1);
  for (int k = 0; k <= n / 2; ++k) {
    long double re = 0, im = 0;
    for (int m = 0; m < n; ++m) {
      const int j = static_cast<int>((static_cast<long long>(k) * m) % n);
      re += x[m] * c[j];
      im -= x[m] * s[j];
    }
    out[k] = static_cast<double>(std::sqrt(re * re + im * im));
  }
  return out;
}

TEST(RealFft, MatchesTheDirectDftForEveryPowerOfTwo) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  for (int n = 2; n <= 8192; n *= 2) {
    std::vector<double> x(n);
    for (double& v : x) v = gauss(rng);
    const std::vector<double> want = dft_magnitudes(x);
    double scale = 0;
    for (double v : want) scale = std::max(scale, v);
    RealFft fft(n);
    std::vector<double> got(n / 2 + 1, -1.0);
    fft.magnitudes(x.data(), got.data());
    for (int k = 0; k <= n / 2; ++k) ASSERT_NEAR(got[k], want[k], 1e-13 * scale) << "n " << n << " bin " << k;
  }
}

TEST(RealFft, KnownSpectra) {
  // A unit impulse at 0 has a flat spectrum; a cosine at bin 3 puts n/2 in bins 3 only.
  const int n = 64;
  RealFft fft(n);
  std::vector<double> x(n, 0.0), mag(n / 2 + 1);
  x[0] = 1;
  fft.magnitudes(x.data(), mag.data());
  for (double v : mag) EXPECT_NEAR(v, 1.0, 1e-15);
  for (int m = 0; m < n; ++m) x[m] = std::cos(2 * M_PI * 3 * m / n);
  fft.magnitudes(x.data(), mag.data());
  for (int k = 0; k <= n / 2; ++k) EXPECT_NEAR(mag[k], k == 3 ? n / 2.0 : 0.0, 1e-12) << k;
}

TEST(RealFft, APrefixOfBinsLeavesTheRestUntouchedAndRepeatsExactly) {
  const int n = 4096;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(n);
  for (double& v : x) v = u(rng);
  RealFft fft(n);
  std::vector<double> all(n / 2 + 1), prefix(n / 2 + 1, -7.0);
  fft.magnitudes(x.data(), all.data());
  fft.magnitudes(x.data(), prefix.data(), 471);
  for (int k = 0; k < 471; ++k) EXPECT_EQ(prefix[k], all[k]) << k;  // same bits: no state kept
  for (int k = 471; k <= n / 2; ++k) EXPECT_EQ(prefix[k], -7.0) << k;
}

}  // namespace
}  // namespace avhmm
