#include "avhmm/augment/band_limit.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "avhmm/augment/convolution.h"

namespace avhmm {
namespace {
constexpr double kPi = 3.14159265358979323846;
// 2 f/fs · sinc(2 f k / fs): the ideal low-pass at f, sampled at tap k.
double ideal_low_pass(double f_over_fs, int k) {
  if (k == 0) return 2.0 * f_over_fs;
  return std::sin(2.0 * kPi * f_over_fs * k) / (kPi * k);
}
}  // namespace

Result<std::vector<float>> band_limit(const std::vector<float>& x, double sample_rate_hz, double low_hz,
                                      double high_hz) {
  if (!(sample_rate_hz > 0))
    return Status::Error("band limit: sample rate " + std::to_string(sample_rate_hz) + " Hz, expected > 0");
  const double nyquist = sample_rate_hz / 2;
  if (!(low_hz >= 0 && low_hz < high_hz && low_hz < nyquist))
    return Status::Error("band limit: band " + std::to_string(low_hz) + ".." + std::to_string(high_hz) +
                         " Hz, expected 0 <= low < high and low below Nyquist " + std::to_string(nyquist) + " Hz");
  const int half = std::max(1, static_cast<int>(std::lround(0.016 * sample_rate_hz)));
  const int taps = 2 * half + 1;
  std::vector<double> h(static_cast<size_t>(taps));
  const double hi = std::min(high_hz, nyquist) / sample_rate_hz, lo = low_hz / sample_rate_hz;
  for (int i = 0; i < taps; ++i) {
    const int k = i - half;
    const double window = 0.42 - 0.5 * std::cos(2 * kPi * i / (taps - 1)) + 0.08 * std::cos(4 * kPi * i / (taps - 1));
    h[static_cast<size_t>(i)] = window * (ideal_low_pass(hi, k) - ideal_low_pass(lo, k));
  }
  return convolve(x, h, half);
}

}  // namespace avhmm
