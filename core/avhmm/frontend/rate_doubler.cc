#include "avhmm/frontend/rate_doubler.h"

#include <cmath>
#include <string>

#include "avhmm/frontend/bandlimited_resampling.h"

namespace avhmm {

Result<RateDoubler> RateDoubler::Create(const RateDoublerOptions& options) {
  if (!(options.cutoff > 0 && options.cutoff <= 1))
    return Status::Error("rate doubler: cutoff " + std::to_string(options.cutoff) + ", expected (0, 1]");
  if (options.zero_crossings < 1 || options.zero_crossings > 256)
    return Status::Error("rate doubler: zero crossings " + std::to_string(options.zero_crossings) + ", expected 1..256");
  RateDoubler d;
  d.half_width_ = static_cast<int>(std::ceil(options.zero_crossings / options.cutoff));
  const int D = d.half_width_;
  // The taps are the band-limited interpolator's response to a unit impulse at D, read at
  // D + d + p/2: one kernel for resampling and for doubling.
  std::vector<float> impulse(static_cast<size_t>(2 * D + 1), 0.f);
  impulse[static_cast<size_t>(D)] = 1.f;
  BandlimitedOptions kernel;
  kernel.zero_crossings = options.zero_crossings;
  for (int p = 0; p < 2; ++p) {
    std::vector<double> positions(static_cast<size_t>(2 * D + 1));
    // g_p[d] multiplies x_{m−d}: the impulse at D seen from position D + d + p/2.
    for (int d = -D; d <= D; ++d) positions[static_cast<size_t>(d + D)] = D + d + 0.5 * p;
    Result<std::vector<float>> response = resample_bandlimited(impulse.data(), impulse.size(), positions, options.cutoff, kernel);
    if (!response.ok()) return response.status();
    d.taps_[p].assign(response->begin(), response->end());
  }
  d.reset();
  return d;
}

void RateDoubler::reset() {
  history_.assign(static_cast<size_t>(2 * half_width_ + 1), 0.0);
  next_ = 0;
  received_ = 0;
  pushed_ = 0;
}

void RateDoubler::emit(std::vector<float>& out) {
  // history_[i] = x_{next_ − D + i}; y_{2m+p} = Σ_d g_p[d] x_{m−d}, x_{m−d} = history_[D − d].
  const int D = half_width_;
  for (int p = 0; p < 2; ++p) {
    double sum = 0;
    for (int d = -D; d <= D; ++d) sum += taps_[p][static_cast<size_t>(d + D)] * history_[static_cast<size_t>(D - d)];
    out.push_back(static_cast<float>(sum));
  }
  ++next_;
}

void RateDoubler::push(const float* x, size_t n, std::vector<float>& out) {
  for (size_t i = 0; i < n; ++i) {
    history_.erase(history_.begin());
    history_.push_back(x[i]);
    ++received_;
    ++pushed_;
    // x_{pushed_ − 1} is the newest; pair m is complete once x_{m + D} is in.
    if (pushed_ - 1 - half_width_ >= next_) emit(out);
  }
}

void RateDoubler::finish(std::vector<float>& out) {
  while (next_ < received_) {
    history_.erase(history_.begin());
    history_.push_back(0.0);
    ++pushed_;
    if (pushed_ - 1 - half_width_ >= next_) emit(out);
  }
  reset();
}

Result<std::vector<float>> double_rate(const float* x, size_t n, const RateDoublerOptions& options) {
  Result<RateDoubler> doubler = RateDoubler::Create(options);
  if (!doubler.ok()) return doubler.status();
  std::vector<float> out;
  out.reserve(2 * n);
  doubler->push(x, n, out);
  doubler->finish(out);
  return out;
}

}  // namespace avhmm
