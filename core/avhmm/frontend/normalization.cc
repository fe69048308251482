#include "avhmm/frontend/normalization.h"

#include <cmath>
#include <string>

namespace avhmm {

Result<FeatureNormalization> estimate_normalization(const std::vector<Eigen::MatrixXd>& sequences,
                                                    double min_stddev) {
  if (!(min_stddev > 0) || !std::isfinite(min_stddev))
    return Status::Error("normalization: min_stddev must be a positive number");
  Eigen::Index D = -1;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const Eigen::MatrixXd& s = sequences[i];
    if (s.rows() == 0) continue;
    if (D < 0) D = s.cols();
    if (s.cols() != D)
      return Status::Error("normalization: sequence " + std::to_string(i) + " has " + std::to_string(s.cols()) +
                           " columns, expected " + std::to_string(D) + " like the first non-empty one");
    if (!s.allFinite()) return Status::Error("normalization: sequence " + std::to_string(i) + " contains NaN or Inf");
  }
  if (D <= 0) return Status::Error("normalization: no frames to estimate mean and stddev from");
  // Shifted sums (shift = the first frame) keep Σx² − (Σx)²/n from cancelling catastrophically.
  Eigen::VectorXd shift;
  Eigen::VectorXd s1 = Eigen::VectorXd::Zero(D), s2 = Eigen::VectorXd::Zero(D);
  double n = 0;
  for (const Eigen::MatrixXd& s : sequences) {
    if (s.rows() == 0) continue;
    if (shift.size() == 0) shift = s.row(0).transpose();
    for (Eigen::Index t = 0; t < s.rows(); ++t) {
      const Eigen::VectorXd d = s.row(t).transpose() - shift;
      s1 += d;
      s2 += d.cwiseProduct(d);
    }
    n += static_cast<double>(s.rows());
  }
  FeatureNormalization norm;
  const Eigen::VectorXd m = s1 / n;
  norm.mean = shift + m;
  norm.stddev = (s2 / n - m.cwiseProduct(m)).cwiseMax(0.0).cwiseSqrt().cwiseMax(min_stddev);
  return norm;
}

Status validate(const FeatureNormalization& norm) {
  if (norm.mean.size() == 0 || norm.mean.size() != norm.stddev.size())
    return Status::Error("normalization: mean has " + std::to_string(norm.mean.size()) + " entries and stddev " +
                         std::to_string(norm.stddev.size()) + ", expected the same non-zero number");
  if (!norm.mean.allFinite()) return Status::Error("normalization: mean contains NaN or Inf");
  for (Eigen::Index d = 0; d < norm.stddev.size(); ++d) {
    if (!(norm.stddev[d] > 0) || !std::isfinite(norm.stddev[d]))
      return Status::Error("normalization: stddev[" + std::to_string(d) + "] = " + std::to_string(norm.stddev[d]) +
                           ", expected a finite value > 0");
  }
  return Status::Ok();
}

Status apply_normalization(const FeatureNormalization& norm, Eigen::Ref<Eigen::MatrixXd> x) {
  AVHMM_RETURN_IF_ERROR(validate(norm));
  if (x.cols() != norm.dim())
    return Status::Error("normalization: features have " + std::to_string(x.cols()) + " columns, expected " +
                         std::to_string(norm.dim()));
  x = (x.rowwise() - norm.mean.transpose()).array().rowwise() / norm.stddev.transpose().array();
  return Status::Ok();
}

Status normalize_frame(const FeatureNormalization& norm, Eigen::Ref<Eigen::VectorXd> frame) {
  AVHMM_RETURN_IF_ERROR(validate(norm));
  if (frame.size() != norm.dim())
    return Status::Error("normalization: frame has " + std::to_string(frame.size()) + " entries, expected " +
                         std::to_string(norm.dim()));
  frame = (frame - norm.mean).cwiseQuotient(norm.stddev);
  return Status::Ok();
}

Result<RunningNormalizer> RunningNormalizer::Create(const FeatureNormalization& norm, double time_constant_frames) {
  AVHMM_RETURN_IF_ERROR(validate(norm));
  if (!(time_constant_frames >= 1) || !std::isfinite(time_constant_frames))
    return Status::Error("normalization: time_constant_frames " + std::to_string(time_constant_frames) +
                         " is invalid, expected >= 1");
  return RunningNormalizer(norm, 1.0 / time_constant_frames);
}

RunningNormalizer::RunningNormalizer(FeatureNormalization norm, double alpha)
    : norm_(std::move(norm)), mean_(norm_.mean), alpha_(alpha) {}

void RunningNormalizer::reset() { mean_ = norm_.mean; }

Status RunningNormalizer::apply(Eigen::Ref<Eigen::VectorXd> frame) {
  if (frame.size() != norm_.dim())
    return Status::Error("normalization: frame has " + std::to_string(frame.size()) + " entries, expected " +
                         std::to_string(norm_.dim()));
  if (!frame.allFinite()) return Status::Error("normalization: frame contains NaN or Inf");
  mean_ += alpha_ * (frame - mean_);
  frame = (frame - mean_).cwiseQuotient(norm_.stddev);
  return Status::Ok();
}

}  // namespace avhmm
