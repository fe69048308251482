// resample_bandlimited against closed forms: integer positions give the samples back, a
// band-limited sine read at fractional and drifting positions gives the sine at those
// positions, a tone above the cutoff is removed instead of aliasing, and errors name the field.
#include "avhmm/frontend/bandlimited_resampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace avhmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> sine(size_t n, double cycles_per_sample, double phase = 0.3) {
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<float>(std::sin(2 * kPi * cycles_per_sample * i + phase));
  return x;
}

TEST(BandlimitedResampling, IntegerPositionsAtFullBandReturnTheSamples) {
  const std::vector<float> x = sine(500, 0.37);
  std::vector<double> p;
  for (int i = -3; i < 503; i += 7) p.push_back(i);
  auto y = resample_bandlimited(x.data(), x.size(), p, 1.0);
  ASSERT_TRUE(y.ok()) << y.message();
  for (size_t k = 0; k < p.size(); ++k) {
    const int i = static_cast<int>(p[k]);
    EXPECT_FLOAT_EQ((*y)[k], i >= 0 && i < 500 ? x[i] : 0.0f) << "position " << i;  // silence outside
  }
}

TEST(BandlimitedResampling, ASineReadAtDriftingPositionsIsTheSineThere) {
  // 1 kHz at 48 kHz, read 5 % slower and 5 % faster than sampled (the clock-drift case).
  const double f = 1000.0 / 48000;
  const std::vector<float> x = sine(48000, f);
  for (const double step : {0.95, 1.05}) {
    std::vector<double> p;
    for (double q = 2000.25; q < 46000; q += step) p.push_back(q);
    auto y = resample_bandlimited(x.data(), x.size(), p, 0.9 * std::min(1.0, 1 / step));
    ASSERT_TRUE(y.ok()) << y.message();
    double worst = 0;
    for (size_t k = 0; k < p.size(); ++k) worst = std::max(worst, std::abs((*y)[k] - std::sin(2 * kPi * f * p[k] + 0.3)));
    EXPECT_LT(worst, 2e-4) << "step " << step;
  }
}

TEST(BandlimitedResampling, ATonePastTheCutoffIsRemovedNotAliased) {
  // 0.9 of Nyquist read at 1.25 samples a step: at the output's rate it would alias to 0.7 of
  // its Nyquist. The cutoff 0.9 / 1.25 = 0.72 of the input's Nyquist stops it.
  const std::vector<float> x = sine(20000, 0.45);
  std::vector<double> p;
  for (double q = 1000.1; q < 19000; q += 1.25) p.push_back(q);
  auto y = resample_bandlimited(x.data(), x.size(), p, 0.72);
  ASSERT_TRUE(y.ok()) << y.message();
  double peak = 0;
  for (float v : *y) peak = std::max(peak, static_cast<double>(std::abs(v)));
  EXPECT_LT(peak, 1e-3);
  // A tone inside the band passes unchanged.
  const std::vector<float> low = sine(20000, 0.2);
  auto passed = resample_bandlimited(low.data(), low.size(), p, 0.72);
  ASSERT_TRUE(passed.ok()) << passed.message();
  double worst = 0;
  for (size_t k = 0; k < p.size(); ++k) worst = std::max(worst, std::abs((*passed)[k] - std::sin(2 * kPi * 0.2 * p[k] + 0.3)));
  EXPECT_LT(worst, 2e-3);
}

TEST(BandlimitedResampling, ErrorsNameTheField) {
  const std::vector<float> x(10, 0.0f);
  EXPECT_NE(resample_bandlimited(x.data(), x.size(), {1.0}, 0).message().find("cutoff 0"), std::string::npos);
  EXPECT_NE(resample_bandlimited(x.data(), x.size(), {1.0}, 1.5).message().find("cutoff"), std::string::npos);
  EXPECT_NE(resample_bandlimited(x.data(), x.size(), {1.0, NAN}, 1).message().find("position 1"), std::string::npos);
  BandlimitedOptions bad;
  bad.zero_crossings = 0;
  EXPECT_NE(resample_bandlimited(x.data(), x.size(), {1.0}, 1, bad).message().find("zero crossings"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
