#include "avhmm/frontend/bandlimited_resampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace avhmm {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The modified Bessel function of the first kind, order 0, by its power series (converges
// for every x; the terms fall below 1e-17 of the sum within ~40 terms for x ≤ 20).
double bessel_i0(double x) {
  double sum = 1, term = 1;
  const double q = x * x / 4;
  for (int k = 1; k < 200 && term > 1e-17 * sum; ++k) {
    term *= q / (static_cast<double>(k) * k);
    sum += term;
  }
  return sum;
}

// h at u = i / steps, i = 0 .. Z·steps (+1 zero past the end, for reading linearly at the edge).
std::vector<double> kernel_table(const BandlimitedOptions& o) {
  const int points = o.zero_crossings * o.table_steps;
  std::vector<double> h(static_cast<size_t>(points) + 2, 0.0);
  const double norm = bessel_i0(o.kaiser_beta);
  h[0] = 1;
  for (int i = 1; i < points; ++i) {
    const double u = static_cast<double>(i) / o.table_steps, r = u / o.zero_crossings;
    h[static_cast<size_t>(i)] = std::sin(kPi * u) / (kPi * u) * bessel_i0(o.kaiser_beta * std::sqrt(1 - r * r)) / norm;
  }
  // Exact zeros of sinc at the integers (sin(πk) is ~1e-16, not 0, in floating point).
  for (int z = 1; z <= o.zero_crossings; ++z) h[static_cast<size_t>(z) * o.table_steps] = 0;
  return h;
}

}  // namespace

Status validate(const BandlimitedOptions& o) {
  if (o.zero_crossings < 1) return Status::Error("band-limited resampling: zero crossings " + std::to_string(o.zero_crossings) + ", expected at least 1");
  if (o.table_steps < 1) return Status::Error("band-limited resampling: table steps " + std::to_string(o.table_steps) + ", expected at least 1");
  if (!(std::isfinite(o.kaiser_beta) && o.kaiser_beta >= 0))
    return Status::Error("band-limited resampling: Kaiser beta " + std::to_string(o.kaiser_beta) + ", expected a number >= 0");
  return Status::Ok();
}

Result<std::vector<float>> resample_bandlimited(const float* x, std::size_t n, const std::vector<double>& positions,
                                                double cutoff, const BandlimitedOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate(options));
  if (!(cutoff > 0 && cutoff <= 1))
    return Status::Error("band-limited resampling: cutoff " + std::to_string(cutoff) + ", expected a fraction of Nyquist in (0, 1]");
  for (size_t k = 0; k < positions.size(); ++k)
    if (!std::isfinite(positions[k]))
      return Status::Error("band-limited resampling: position " + std::to_string(k) + " is not finite");
  const std::vector<double> h = kernel_table(options);
  const double steps = options.table_steps, reach = options.zero_crossings / cutoff;
  const double last = static_cast<double>(options.zero_crossings) * options.table_steps;
  std::vector<float> y(positions.size(), 0.0f);
  const auto count = static_cast<std::int64_t>(n);
  for (size_t k = 0; k < positions.size(); ++k) {
    const double p = positions[k];
    const auto lo = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(p - reach)) + 1);
    const auto hi = std::min<std::int64_t>(count - 1, static_cast<std::int64_t>(std::ceil(p + reach)) - 1);
    double sum = 0;
    for (std::int64_t i = lo; i <= hi; ++i) {
      const double t = std::abs(p - static_cast<double>(i)) * cutoff * steps;  // |u| in table steps
      if (t >= last) continue;
      const auto j = static_cast<size_t>(t);
      const double w = t - static_cast<double>(j);
      sum += x[i] * (h[j] + w * (h[j + 1] - h[j]));
    }
    y[k] = static_cast<float>(cutoff * sum);
  }
  return y;
}

}  // namespace avhmm
