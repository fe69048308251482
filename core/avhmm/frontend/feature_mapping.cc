#include "avhmm/frontend/feature_mapping.h"

#include <cmath>
#include <limits>
#include <string>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

// Posteriors p(k | y) into post [K]; returns log p(y).
double posteriors(const FeatureMapping& m, const Eigen::VectorXd& norms, const Eigen::Ref<const Eigen::VectorXd>& y,
                  Eigen::VectorXd& post) {
  const int K = m.components();
  double best = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < K; ++k) {
    const double d2 = ((y.transpose() - m.means.row(k)).array().square() / m.variances.row(k).array()).sum();
    post[k] = norms[k] - 0.5 * d2;
    if (post[k] > best) best = post[k];
  }
  double sum = 0;
  for (int k = 0; k < K; ++k) sum += (post[k] = std::exp(post[k] - best));
  post /= sum;
  return best + std::log(sum);
}

Status check_pairs(const std::vector<Eigen::MatrixXd>& noisy, const std::vector<Eigen::MatrixXd>& clean, int64_t& frames) {
  if (noisy.size() != clean.size())
    return Status::Error("feature mapping: " + std::to_string(noisy.size()) + " noisy sequences, " +
                         std::to_string(clean.size()) + " clean, expected one clean twin each");
  frames = 0;
  for (size_t i = 0; i < noisy.size(); ++i) {
    if (noisy[i].rows() != clean[i].rows() || noisy[i].cols() != clean[i].cols())
      return Status::Error("feature mapping: pair " + std::to_string(i) + " is " + std::to_string(noisy[i].rows()) +
                           "×" + std::to_string(noisy[i].cols()) + " noisy, " + std::to_string(clean[i].rows()) +
                           "×" + std::to_string(clean[i].cols()) + " clean, expected the same shape");
    if (noisy[i].cols() != noisy[0].cols())
      return Status::Error("feature mapping: pair " + std::to_string(i) + " has " + std::to_string(noisy[i].cols()) +
                           " dimensions, pair 0 " + std::to_string(noisy[0].cols()));
    if (!noisy[i].allFinite() || !clean[i].allFinite())
      return Status::Error("feature mapping: pair " + std::to_string(i) + " has non-finite entries");
    frames += noisy[i].rows();
  }
  if (frames == 0 || noisy[0].cols() == 0) return Status::Error("feature mapping: no frames to fit on");
  return Status::Ok();
}

}  // namespace

Eigen::VectorXd mapping_log_norms(const FeatureMapping& m) {
  Eigen::VectorXd c(m.components());
  for (int k = 0; k < m.components(); ++k)
    c[k] = std::log(m.weights[k]) - 0.5 * (m.variances.row(k).array().log() + kLog2Pi).sum();
  return c;
}

Status validate(const FeatureMapping& m) {
  const int K = m.components(), D = m.dim();
  if (K < 1 || D < 1) return Status::Error("feature mapping: expected at least one component and one dimension");
  if (m.means.rows() != K || m.variances.rows() != K || m.variances.cols() != D || m.offsets.rows() != K ||
      m.offsets.cols() != D)
    return Status::Error("feature mapping: weights [" + std::to_string(K) + "], means [" + std::to_string(m.means.rows()) +
                         ", " + std::to_string(D) + "], expected variances and offsets of the means' shape");
  if (!m.weights.allFinite() || !m.means.allFinite() || !m.variances.allFinite() || !m.offsets.allFinite())
    return Status::Error("feature mapping: non-finite entries");
  if ((m.weights.array() <= 0).any()) return Status::Error("feature mapping: a weight <= 0, expected > 0");
  if (std::abs(m.weights.sum() - 1) > 1e-6)
    return Status::Error("feature mapping: weights sum to " + std::to_string(m.weights.sum()) + ", expected 1");
  if ((m.variances.array() <= 0).any()) return Status::Error("feature mapping: a variance <= 0, expected > 0");
  return Status::Ok();
}

Result<FeatureMapping> fit_feature_mapping(const std::vector<Eigen::MatrixXd>& noisy,
                                           const std::vector<Eigen::MatrixXd>& clean,
                                           const FeatureMappingOptions& options) {
  int64_t frames = 0;
  AVHMM_RETURN_IF_ERROR(check_pairs(noisy, clean, frames));
  const int K = options.components, D = static_cast<int>(noisy[0].cols());
  if (K < 1 || K > 4096) return Status::Error("feature mapping: components " + std::to_string(K) + ", expected 1..4096");
  if (options.iterations < 0 || options.iterations > 1000)
    return Status::Error("feature mapping: iterations " + std::to_string(options.iterations) + ", expected 0..1000");
  if (!(options.variance_floor > 0) || !std::isfinite(options.variance_floor))
    return Status::Error("feature mapping: variance floor must be > 0");
  if (!(options.offset_prior_frames >= 0) || !std::isfinite(options.offset_prior_frames))
    return Status::Error("feature mapping: offset prior must be >= 0");
  if (frames < K)
    return Status::Error("feature mapping: " + std::to_string(frames) + " frames for " + std::to_string(K) +
                         " components, expected at least one frame each");

  // Row index → (sequence, row), for drawing the initial means.
  auto row_at = [&](int64_t index) -> Eigen::Ref<const Eigen::RowVectorXd> {
    for (const auto& y : noisy) {
      if (index < y.rows()) return y.row(index);
      index -= y.rows();
    }
    return noisy.back().row(noisy.back().rows() - 1);
  };

  FeatureMapping m;
  m.weights = Eigen::VectorXd::Constant(K, 1.0 / K);
  m.means.resize(K, D);
  Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(D), square = Eigen::RowVectorXd::Zero(D);
  for (const auto& y : noisy) {
    mean += y.colwise().sum();
    square += y.array().square().matrix().colwise().sum();
  }
  mean /= static_cast<double>(frames);
  const Eigen::RowVectorXd variance =
      (square / static_cast<double>(frames) - mean.array().square().matrix()).cwiseMax(options.variance_floor);
  m.variances = variance.replicate(K, 1);
  m.offsets = Eigen::MatrixXd::Zero(K, D);
  Random random(options.seed);
  for (int k = 0; k < K; ++k) m.means.row(k) = row_at(static_cast<int64_t>(random.below(frames)));

  Eigen::VectorXd post(K);
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    const Eigen::VectorXd norms = mapping_log_norms(m);
    Eigen::VectorXd n = Eigen::VectorXd::Zero(K);
    Eigen::MatrixXd s1 = Eigen::MatrixXd::Zero(K, D), s2 = Eigen::MatrixXd::Zero(K, D);
    for (const auto& y : noisy)
      for (Eigen::Index t = 0; t < y.rows(); ++t) {
        posteriors(m, norms, y.row(t).transpose(), post);
        n += post;
        s1.noalias() += post * y.row(t);
        s2.noalias() += post * y.row(t).array().square().matrix();
      }
    for (int k = 0; k < K; ++k) {
      if (n[k] < 1e-3) {  // an empty component restarts at a frame drawn from the seed
        m.means.row(k) = row_at(static_cast<int64_t>(random.below(frames)));
        m.variances.row(k) = variance;
        n[k] = 1e-3;
        continue;
      }
      m.means.row(k) = s1.row(k) / n[k];
      m.variances.row(k) =
          (s2.row(k) / n[k] - m.means.row(k).array().square().matrix()).cwiseMax(options.variance_floor);
    }
    m.weights = n / n.sum();
  }

  const Eigen::VectorXd norms = mapping_log_norms(m);
  Eigen::VectorXd n = Eigen::VectorXd::Zero(K);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(K, D);
  for (size_t i = 0; i < noisy.size(); ++i)
    for (Eigen::Index t = 0; t < noisy[i].rows(); ++t) {
      posteriors(m, norms, noisy[i].row(t).transpose(), post);
      n += post;
      sum.noalias() += post * (clean[i].row(t) - noisy[i].row(t));
    }
  for (int k = 0; k < K; ++k) m.offsets.row(k) = sum.row(k) / (n[k] + options.offset_prior_frames + 1e-12);
  AVHMM_RETURN_IF_ERROR(validate(m));
  return m;
}

void map_frame(const FeatureMapping& mapping, const Eigen::VectorXd& log_norms, Eigen::Ref<Eigen::VectorXd> frame,
               Eigen::VectorXd& scratch) {
  scratch.resize(mapping.components());
  posteriors(mapping, log_norms, frame, scratch);
  frame.noalias() += mapping.offsets.transpose() * scratch;
}

Status apply_feature_mapping(const FeatureMapping& mapping, Eigen::Ref<Eigen::MatrixXd> x) {
  AVHMM_RETURN_IF_ERROR(validate(mapping));
  if (x.cols() != mapping.dim())
    return Status::Error("feature mapping: frames have " + std::to_string(x.cols()) + " dimensions, the mapping " +
                         std::to_string(mapping.dim()));
  if (!x.allFinite()) return Status::Error("feature mapping: non-finite input frames");
  const Eigen::VectorXd norms = mapping_log_norms(mapping);
  Eigen::VectorXd frame(mapping.dim()), post(mapping.components());
  for (Eigen::Index t = 0; t < x.rows(); ++t) {  // map_frame per row, so batch = streaming bit for bit
    frame = x.row(t).transpose();
    map_frame(mapping, norms, frame, post);
    x.row(t) = frame.transpose();
  }
  return Status::Ok();
}

}  // namespace avhmm
