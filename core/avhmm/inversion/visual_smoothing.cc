#include "avhmm/inversion/visual_smoothing.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace avhmm {

Status validate_smoothing_sigma(double sigma_frames) {
  if (!std::isfinite(sigma_frames) || sigma_frames < 0 || sigma_frames > kMaxSmoothingSigmaFrames)
    return Status::Error("smoothing: sigma " + std::to_string(sigma_frames) + " frames is invalid, expected 0 (off) .. " +
                         std::to_string(static_cast<int>(kMaxSmoothingSigmaFrames)));
  return Status::Ok();
}

int smoothing_radius(double sigma_frames) {
  return sigma_frames > 0 ? static_cast<int>(std::ceil(2 * sigma_frames)) : 0;
}

void smooth_frame(const Eigen::Ref<const Eigen::MatrixXd>& track, int t, double sigma_frames, int max_future,
                  Eigen::Ref<Eigen::VectorXd> out) {
  const int radius = smoothing_radius(sigma_frames);
  const int first = std::max(0, t - radius);
  const int last = std::min<int>(static_cast<int>(track.cols()) - 1, t + std::min(radius, std::max(0, max_future)));
  if (radius == 0 || first == last) {
    out = track.col(t);
    return;
  }
  out.setZero();
  double total = 0;
  for (int s = first; s <= last; ++s) {
    const double k = s - t, w = std::exp(-0.5 * k * k / (sigma_frames * sigma_frames));
    out += w * track.col(s);
    total += w;
  }
  out /= total;  // ≥ w_0 = 1, never 0
}

Eigen::MatrixXd smooth_track(const Eigen::Ref<const Eigen::MatrixXd>& track, double sigma_frames) {
  Eigen::MatrixXd out(track.rows(), track.cols());
  if (smoothing_radius(sigma_frames) == 0) {
    out = track;
    return out;
  }
  Eigen::VectorXd frame(track.rows());
  for (Eigen::Index t = 0; t < track.cols(); ++t) {
    smooth_frame(track, static_cast<int>(t), sigma_frames, smoothing_radius(sigma_frames), frame);
    out.col(t) = frame;
  }
  return out;
}

}  // namespace avhmm
