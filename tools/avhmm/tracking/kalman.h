// A constant-velocity Kalman filter for one mark in the image plane: state [x, y, vx, vy]
// (pixels, pixels/frame), white acceleration noise, position measurements. It predicts
// where a mark will be in the next frame, which is what keeps identities when marks move.
#pragma once

#include <Eigen/Core>

namespace avhmm::tracking {

struct KalmanOptions {
  double acceleration_px = 1.5;  // σ of the per-frame velocity change (lips accelerate fast)
  double measurement_px = 0.5;   // σ of a centroid
  double initial_velocity_px = 3; // σ of the unknown velocity at the first frame
};

class ConstantVelocityKalman {
 public:
  ConstantVelocityKalman(const Eigen::Vector2d& position, const KalmanOptions& options);
  // Advances one frame; `velocity_damping` < 1 while the mark is unseen, so a lost mark's
  // prediction stops rather than flying off along its last velocity.
  void predict(double velocity_damping = 1.0);
  void update(const Eigen::Vector2d& measured);
  Eigen::Vector2d position() const { return state_.head<2>(); }
  Eigen::Vector2d velocity() const { return state_.tail<2>(); }
  // σ of the predicted position (mean of the x and y variances' square roots).
  double position_sigma() const;

 private:
  KalmanOptions options_;
  Eigen::Vector4d state_;
  Eigen::Matrix4d covariance_;
};

}  // namespace avhmm::tracking
