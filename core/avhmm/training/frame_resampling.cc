#include "avhmm/training/frame_resampling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace avhmm {

namespace {

std::string number(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

}  // namespace

Result<Eigen::MatrixXd> resample_tracked_frames(const std::vector<double>& times_s,
                                                const Eigen::Ref<const Eigen::MatrixXd>& x, double frame_rate_hz,
                                                double max_gap_s, Eigen::Index frames) {
  if (!(std::isfinite(frame_rate_hz) && frame_rate_hz > 0))
    return Status::Error("resampling: frame rate " + number(frame_rate_hz) + " Hz, expected a positive number");
  if (!(std::isfinite(max_gap_s) && max_gap_s > 0))
    return Status::Error("resampling: max gap " + number(max_gap_s) + " s, expected a positive number of seconds");
  if (frames < 0) return Status::Error("resampling: frames " + std::to_string(frames) + ", expected 0 (through the last tracked frame) or more");
  const Eigen::Index n = static_cast<Eigen::Index>(times_s.size());
  if (n == 0) return Status::Error("resampling: times is empty, expected one time per tracked frame");
  if (x.rows() != n)
    return Status::Error("resampling: " + std::to_string(x.rows()) + " tracked frames but " + std::to_string(n) +
                         " times, expected one time per frame");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(times_s[i])) return Status::Error("resampling: times[" + std::to_string(i) + "] is not finite");
    if (i > 0 && !(times_s[i] > times_s[i - 1]))
      return Status::Error("resampling: times[" + std::to_string(i) + "] = " + number(times_s[i]) + " s is not after times[" +
                           std::to_string(i - 1) + "] = " + number(times_s[i - 1]) + " s; times must increase");
  }
  if (frames == 0) {
    if (times_s.back() < 0)
      return Status::Error("resampling: the last tracked time " + number(times_s.back()) + " s is before 0: no grid frame");
    frames = static_cast<Eigen::Index>(std::floor(times_s.back() * frame_rate_hz)) + 1;
  }
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(frames, x.cols(), std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index k = 0; k < frames; ++k) {
    const double tau = static_cast<double>(k) / frame_rate_hz;
    // i: the last tracked frame at or before τ.
    const auto after = std::upper_bound(times_s.begin(), times_s.end(), tau);
    if (after == times_s.begin()) continue;  // before the first tracked frame
    const Eigen::Index i = (after - times_s.begin()) - 1;
    if (times_s[i] == tau) {
      out.row(k) = x.row(i);
      continue;
    }
    if (i + 1 >= n || times_s[i + 1] - times_s[i] > max_gap_s) continue;  // after the last, or a gap
    const double w = (tau - times_s[i]) / (times_s[i + 1] - times_s[i]);
    out.row(k) = (1 - w) * x.row(i) + w * x.row(i + 1);
  }
  return out;
}

Eigen::MatrixXd resample_constant_rate(const Eigen::Ref<const Eigen::MatrixXd>& x, double from_hz, double to_hz,
                                       Eigen::Index frames) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd out(frames, x.cols());
  for (Eigen::Index k = 0; k < frames; ++k) {
    const double pos = k / to_hz * from_hz;
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(pos), n - 1);
    const double w = std::min(pos - static_cast<double>(i), 1.0);
    out.row(k) = i + 1 < n ? ((1 - w) * x.row(i) + w * x.row(i + 1)).eval() : x.row(n - 1).eval();
  }
  return out;
}

Result<double> average_frame_rate(const std::vector<double>& times_s) {
  if (times_s.size() < 2)
    return Status::Error("frame rate: " + std::to_string(times_s.size()) + " frame time(s), expected at least 2");
  std::vector<double> intervals;
  for (size_t i = 0; i + 1 < times_s.size(); ++i) {
    if (!(std::isfinite(times_s[i]) && std::isfinite(times_s[i + 1])))
      return Status::Error("frame rate: the time of frame " + std::to_string(std::isfinite(times_s[i]) ? i + 1 : i) + " is not finite");
    if (!(times_s[i + 1] > times_s[i]))
      return Status::Error("frame rate: frame " + std::to_string(i + 1) + " at " + number(times_s[i + 1]) + " s is not after frame " +
                           std::to_string(i) + " at " + number(times_s[i]) + " s");
    intervals.push_back(times_s[i + 1] - times_s[i]);
  }
  std::vector<double> sorted = intervals;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double sum = 0;
  int count = 0;
  for (double d : intervals)
    if (d <= 1.5 * median) sum += d, ++count;
  const double rate = count / sum;
  const double whole = std::round(rate), ntsc = std::round(rate * 1.001) * 1000 / 1001;
  if (whole > 0 && std::abs(rate - whole) <= 1e-5 * rate) return whole;
  if (ntsc > 0 && std::abs(rate - ntsc) <= 1e-5 * rate) return ntsc;
  return rate;
}

}  // namespace avhmm
