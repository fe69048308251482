#include "avhmm/tracking/kalman.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace avhmm::tracking {

ConstantVelocityKalman::ConstantVelocityKalman(const Eigen::Vector2d& position, const KalmanOptions& options)
    : options_(options) {
  state_ << position, 0, 0;
  covariance_.setZero();
  covariance_.diagonal() << options.measurement_px * options.measurement_px,
      options.measurement_px * options.measurement_px, options.initial_velocity_px * options.initial_velocity_px,
      options.initial_velocity_px * options.initial_velocity_px;
}

void ConstantVelocityKalman::predict(double velocity_damping) {
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = 1;
  f(2, 2) = f(3, 3) = velocity_damping;
  // Discrete white-noise acceleration over one frame: G = [1/2, 1]ᵀ per axis, Q = G Gᵀ σ².
  const double q = options_.acceleration_px * options_.acceleration_px;
  Eigen::Matrix4d noise = Eigen::Matrix4d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    noise(axis, axis) = 0.25 * q;
    noise(axis, axis + 2) = noise(axis + 2, axis) = 0.5 * q;
    noise(axis + 2, axis + 2) = q;
  }
  state_ = f * state_;
  covariance_ = f * covariance_ * f.transpose() + noise;
}

void ConstantVelocityKalman::update(const Eigen::Vector2d& measured) {
  // H = [I 0]: innovation covariance S = P_pp + R, gain K = P_·p S⁻¹ (Cholesky solve).
  const Eigen::Matrix2d s =
      covariance_.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * options_.measurement_px * options_.measurement_px;
  const Eigen::LLT<Eigen::Matrix2d> llt(s);
  const Eigen::Matrix<double, 4, 2> gain = llt.solve(covariance_.topRows<2>()).transpose();
  state_ += gain * (measured - state_.head<2>());
  covariance_ -= gain * covariance_.topRows<2>();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
}

double ConstantVelocityKalman::position_sigma() const {
  return 0.5 * (std::sqrt(covariance_(0, 0)) + std::sqrt(covariance_(1, 1)));
}

}  // namespace avhmm::tracking
