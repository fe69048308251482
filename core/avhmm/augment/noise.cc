#include "avhmm/augment/noise.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "avhmm/common/random.h"

namespace avhmm {

double mean_square(const std::vector<float>& x) {
  if (x.empty()) return 0;
  double sum = 0;
  for (float v : x) sum += static_cast<double>(v) * v;
  return sum / static_cast<double>(x.size());
}

namespace {
void normalise(std::vector<double>& x, std::vector<float>* out) {
  double sum = 0;
  for (double v : x) sum += v * v;
  const double scale = sum > 0 ? 1.0 / std::sqrt(sum / static_cast<double>(x.size())) : 0.0;
  out->resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) (*out)[i] = static_cast<float>(x[i] * scale);
}
}  // namespace

std::vector<float> pink_noise(int n, std::uint64_t seed) {
  Random random(seed);
  std::vector<double> y(static_cast<size_t>(std::max(n, 0)));
  // Kellet's refined filter: six first-order sections plus a direct term.
  double b0 = 0, b1 = 0, b2 = 0, b3 = 0, b4 = 0, b5 = 0, b6 = 0;
  // 2 s of warm-up so the slowest section (pole 0.99886) has settled at any rate.
  for (int i = -32000; i < n; ++i) {
    const double white = random.normal();
    b0 = 0.99886 * b0 + white * 0.0555179;
    b1 = 0.99332 * b1 + white * 0.0750759;
    b2 = 0.96900 * b2 + white * 0.1538520;
    b3 = 0.86650 * b3 + white * 0.3104856;
    b4 = 0.55000 * b4 + white * 0.5329522;
    b5 = -0.7616 * b5 - white * 0.0168980;
    const double pink = b0 + b1 + b2 + b3 + b4 + b5 + b6 + white * 0.5362;
    b6 = white * 0.115926;
    if (i >= 0) y[static_cast<size_t>(i)] = pink;
  }
  std::vector<float> out;
  normalise(y, &out);
  return out;
}

Result<std::vector<float>> babble(const std::vector<std::vector<float>>& bank, int talkers, int n,
                                  std::uint64_t seed, double sample_rate_hz) {
  if (talkers < 1) return Status::Error("babble: talkers " + std::to_string(talkers) + ", expected at least 1");
  if (n < 0) return Status::Error("babble: length " + std::to_string(n) + ", expected 0 or more");
  const size_t min_length = static_cast<size_t>(std::ceil(0.5 * sample_rate_hz));
  std::vector<int> usable;
  for (size_t i = 0; i < bank.size(); ++i)
    if (bank[i].size() >= min_length && mean_square(bank[i]) > 0) usable.push_back(static_cast<int>(i));
  if (usable.empty())
    return Status::Error("babble: the bank has no voice of at least 0.5 s (" + std::to_string(bank.size()) + " entries)");
  Random random(seed);
  std::vector<double> sum(static_cast<size_t>(n), 0.0);
  int previous = -1;
  for (int k = 0; k < talkers; ++k) {
    int pick = usable[random.below(usable.size())];
    if (pick == previous && usable.size() > 1) pick = usable[(std::find(usable.begin(), usable.end(), pick) - usable.begin() + 1) % usable.size()];
    previous = pick;
    const std::vector<float>& voice = bank[static_cast<size_t>(pick)];
    const double gain = 1.0 / std::sqrt(mean_square(voice));
    const size_t offset = random.below(voice.size());
    for (size_t t = 0; t < sum.size(); ++t) sum[t] += gain * voice[(offset + t) % voice.size()];
  }
  std::vector<float> out;
  normalise(sum, &out);
  return out;
}

Result<std::vector<float>> mix_at_snr(const std::vector<float>& x, const std::vector<float>& noise, double snr_db) {
  if (!std::isfinite(snr_db)) return Status::Error("mix: snr_db is not finite");
  if (noise.size() < x.size())
    return Status::Error("mix: the noise has " + std::to_string(noise.size()) + " samples, expected at least " +
                         std::to_string(x.size()));
  const double signal = mean_square(x);
  if (signal == 0) return x;
  const std::vector<float> head(noise.begin(), noise.begin() + static_cast<std::ptrdiff_t>(x.size()));
  const double noise_power = mean_square(head);
  if (!(noise_power > 0)) return Status::Error("mix: the noise is silent");
  const double gain = std::sqrt(signal / (noise_power * std::pow(10.0, snr_db / 10.0)));
  std::vector<float> y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y[i] = static_cast<float>(x[i] + gain * head[i]);
  return y;
}

}  // namespace avhmm
