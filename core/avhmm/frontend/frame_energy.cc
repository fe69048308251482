#include "avhmm/frontend/frame_energy.h"

#include <algorithm>
#include <cmath>

namespace avhmm {

Eigen::VectorXd frame_log_energy(const float* samples, size_t count, double sample_rate_hz, double frame_rate_hz,
                                 int frames, double window_s) {
  Eigen::VectorXd out(std::max(frames, 0));
  const long width = std::max(1L, std::lround(window_s * sample_rate_hz));
  for (int t = 0; t < frames; ++t) {
    const long centre = std::lround(t / frame_rate_hz * sample_rate_hz);
    const long begin = centre - width / 2;
    double sum = 0;
    for (long n = std::max(begin, 0L); n < std::min(begin + width, static_cast<long>(count)); ++n)
      sum += static_cast<double>(samples[n]) * samples[n];
    out(t) = 0.5 * std::log(sum / width + 1e-10);
  }
  return out;
}

}  // namespace avhmm
