#include "avhmm/frontend/normalization.h"

#include <algorithm>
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
  if (!(norm.adapt_prior_frames >= 0) || !std::isfinite(norm.adapt_prior_frames))
    return Status::Error("normalization: adapt_prior_frames " + std::to_string(norm.adapt_prior_frames) +
                         ", expected a finite value >= 0");
  const double tau = norm.adapt_time_constant_frames;
  if (!(tau == 0 || (tau >= 1 && std::isfinite(tau))))
    return Status::Error("normalization: adapt_time_constant_frames " + std::to_string(tau) + ", expected 0 (off) or >= 1");
  return Status::Ok();
}

Status apply_normalization(const FeatureNormalization& norm, Eigen::Ref<Eigen::MatrixXd> x) {
  AVHMM_RETURN_IF_ERROR(validate(norm));
  if (x.cols() != norm.dim())
    return Status::Error("normalization: features have " + std::to_string(x.cols()) + " columns, expected " +
                         std::to_string(norm.dim()));
  if (!norm.adaptive()) {
    x = (x.rowwise() - norm.mean.transpose()).array().rowwise() / norm.stddev.transpose().array();
    return Status::Ok();
  }
  auto running = RunningNormalizer::Create(norm);
  if (!running.ok()) return running.status();
  Eigen::VectorXd frame(norm.dim());
  for (Eigen::Index t = 0; t < x.rows(); ++t) {
    frame = x.row(t).transpose();
    const Status s = running->apply(frame);
    if (!s.ok()) return Status::Error("normalization: frame " + std::to_string(t) + ": " + s.message());
    x.row(t) = frame.transpose();
  }
  return Status::Ok();
}

Result<RunningNormalizer> RunningNormalizer::Create(const FeatureNormalization& norm) {
  AVHMM_RETURN_IF_ERROR(validate(norm));
  return RunningNormalizer(norm);
}

RunningNormalizer::RunningNormalizer(FeatureNormalization norm) : norm_(std::move(norm)) {
  min_variance_ = (0.1 * norm_.stddev).array().square();
  reset();
}

void RunningNormalizer::reset() {
  mean_ = norm_.mean;
  variance_ = norm_.stddev.array().square();
  frames_ = 0;
}

Status RunningNormalizer::apply(Eigen::Ref<Eigen::VectorXd> frame) {
  if (frame.size() != norm_.dim())
    return Status::Error("normalization: frame has " + std::to_string(frame.size()) + " entries, expected " +
                         std::to_string(norm_.dim()));
  if (!frame.allFinite()) return Status::Error("normalization: frame contains NaN or Inf");
  if (!norm_.adaptive()) {
    frame = (frame - norm_.mean).cwiseQuotient(norm_.stddev);
    return Status::Ok();
  }
  const double w = 1.0 / std::min(norm_.adapt_prior_frames + frames_ + 1, norm_.adapt_time_constant_frames);
  frames_ += 1;
  mean_ += w * (frame - mean_);
  frame -= mean_;
  if (norm_.adapt_variance) {
    variance_ += w * (frame.array().square().matrix() - variance_);
    frame.array() /= variance_.cwiseMax(min_variance_).array().sqrt();
  } else {
    frame.array() /= norm_.stddev.array();
  }
  return Status::Ok();
}

}  // namespace avhmm
