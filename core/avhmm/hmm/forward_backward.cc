#include "avhmm/hmm/forward_backward.h"

#include <cmath>
#include <limits>
#include <string>

#include "avhmm/common/log_math.h"

namespace avhmm {
namespace {

Status check_inputs(const char* who, const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                    const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition) {
  const Eigen::Index n = initial.size();
  const std::string w = who;
  if (n == 0) return Status::Error(w + ": initial has no states, expected N >= 1");
  if (transition.rows() != n || transition.cols() != n)
    return Status::Error(w + ": transition is " + std::to_string(transition.rows()) + "x" +
                         std::to_string(transition.cols()) + ", expected " + std::to_string(n) +
                         "x" + std::to_string(n) + " (N from initial)");
  if (log_emission.cols() != n)
    return Status::Error(w + ": log_emission has " + std::to_string(log_emission.cols()) +
                         " columns, expected N = " + std::to_string(n));
  if (log_emission.rows() == 0) return Status::Error(w + ": log_emission has no frames, expected T >= 1");
  if (!(initial.array() >= 0).all() || !initial.allFinite())
    return Status::Error(w + ": initial has a negative or non-finite probability");
  if (!(transition.array() >= 0).all() || !transition.allFinite())
    return Status::Error(w + ": transition has a negative or non-finite probability");
  for (Eigen::Index t = 0; t < log_emission.rows(); ++t)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = log_emission(t, j);
      if (std::isnan(v) || v == std::numeric_limits<double>::infinity())
        return Status::Error(w + ": log_emission(" + std::to_string(t) + ", " + std::to_string(j) +
                             ") is " + (std::isnan(v) ? "NaN" : "+Inf") +
                             ", expected a log-likelihood (finite or -Inf)");
    }
  return Status::Ok();
}

// log Σ_i exp(a_i + b_i) over two columns, kLogZero when every term is.
double log_sum_exp_of_sum(const double* a, const double* b, Eigen::Index n) {
  double mx = kLogZero;
  for (Eigen::Index i = 0; i < n; ++i) mx = std::max(mx, a[i] + b[i]);
  if (mx == kLogZero) return kLogZero;
  double s = 0;
  for (Eigen::Index i = 0; i < n; ++i) s += std::exp(a[i] + b[i] - mx);
  return mx + std::log(s);
}

}  // namespace

Result<ForwardBackward> forward_backward_log(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                             const Eigen::VectorXd& initial,
                                             const Eigen::MatrixXd& transition) {
  AVHMM_RETURN_IF_ERROR(check_inputs("forward_backward_log", log_emission, initial, transition));
  const Eigen::Index T = log_emission.rows(), N = initial.size();
  // Frames are columns internally so that a frame's N values are contiguous; log_a's
  // column j is log A(:, j) (forward), log_at's column i is log A(i, :) (backward).
  const Eigen::MatrixXd le = log_emission.transpose();             // [N, T]
  // std::log, not Eigen's vectorised log, which clamps subnormal probabilities.
  const Eigen::MatrixXd log_a = transition.unaryExpr([](double v) { return std::log(v); });
  const Eigen::MatrixXd log_at = log_a.transpose();
  Eigen::MatrixXd la(N, T), lb(N, T);

  // Forward (Rabiner eq. 19-20): log α_t(j) = log b_j(o_t) + log Σ_i α_{t-1}(i) a_ij.
  la.col(0) = initial.unaryExpr([](double v) { return std::log(v); }) + le.col(0);
  for (Eigen::Index t = 1; t < T; ++t)
    for (Eigen::Index j = 0; j < N; ++j)
      la(j, t) = le(j, t) + log_sum_exp_of_sum(&la(0, t - 1), &log_a(0, j), N);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(N);
  const double ll = log_sum_exp_of_sum(&la(0, T - 1), zeros.data(), N);
  if (!std::isfinite(ll))
    return Status::Error("forward_backward_log: the sequence has zero probability under the model "
                         "(log P(O | lambda) = -Inf)");

  // Backward (eq. 24-25): log β_t(i) = log Σ_j a_ij b_j(o_{t+1}) β_{t+1}(j).
  lb.col(T - 1).setZero();
  Eigen::VectorXd next(N);
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    next = le.col(t + 1) + lb.col(t + 1);
    for (Eigen::Index i = 0; i < N; ++i) lb(i, t) = log_sum_exp_of_sum(&log_at(0, i), next.data(), N);
  }

  ForwardBackward out;
  // γ_t(j) = α_t(j) β_t(j) / P(O | λ) (eq. 27), renormalised against rounding.
  Eigen::MatrixXd gamma = (la + lb).array() - ll;
  gamma = gamma.array().exp();
  for (Eigen::Index t = 0; t < T; ++t) gamma.col(t) /= gamma.col(t).sum();
  out.state_posteriors = gamma.transpose();
  // Σ_t ξ_t(i,j) = Σ_t α_t(i) a_ij b_j(o_{t+1}) β_{t+1}(j) / P(O | λ) (eq. 37).
  // Each ξ_t is renormalised to sum 1, like γ_t: with |log P(O)| ~ 1e5 the rounding of
  // log α + log β - log P(O) would otherwise add up over the frames.
  out.transition_counts = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd xi_t(N, N);
  for (Eigen::Index t = 0; t + 1 < T; ++t) {
    next = le.col(t + 1) + lb.col(t + 1);
    for (Eigen::Index j = 0; j < N; ++j)
      for (Eigen::Index i = 0; i < N; ++i) {
        const double v = la(i, t) + log_a(i, j) + next[j] - ll;
        xi_t(i, j) = v == kLogZero ? 0.0 : std::exp(v);
      }
    out.transition_counts += xi_t / xi_t.sum();
  }
  out.log_likelihood = ll;
  return out;
}

Result<ForwardBackward> forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                const Eigen::VectorXd& initial,
                                                const Eigen::MatrixXd& transition) {
  AVHMM_RETURN_IF_ERROR(check_inputs("forward_backward_scaled", log_emission, initial, transition));
  const Eigen::Index T = log_emission.rows(), N = initial.size();
  // b_j(o_t) / max_j b_j(o_t): every frame has an emission of 1, so only the transitions
  // can make a scale factor underflow.
  Eigen::MatrixXd b = log_emission.transpose();  // [N, T]
  Eigen::VectorXd frame_max(T);
  for (Eigen::Index t = 0; t < T; ++t) {
    frame_max[t] = b.col(t).maxCoeff();
    if (frame_max[t] == kLogZero)
      return Status::Error("forward_backward_scaled: frame " + std::to_string(t) +
                           " has zero likelihood in every state (the sequence has zero probability)");
    b.col(t) = (b.col(t).array() - frame_max[t]).exp();
  }
  auto underflow = [](Eigen::Index t, double c) {
    return Status::Error("forward_backward_scaled: scale factor underflowed at frame " +
                         std::to_string(t) + " (c_t = " + std::to_string(c) +
                         "): the sequence is too improbable for scaled recursions; use "
                         "forward_backward_log (log-domain) instead");
  };
  const Eigen::MatrixXd at = transition.transpose();
  Eigen::MatrixXd alpha(N, T), beta(N, T);
  Eigen::VectorXd scale(T);
  // Forward with α̂_t = α_t / Π_{s<=t} c_s, Σ_j α̂_t(j) = 1.
  alpha.col(0) = initial.cwiseProduct(b.col(0));
  for (Eigen::Index t = 0; t < T; ++t) {
    if (t > 0) alpha.col(t).noalias() = (at * alpha.col(t - 1)).cwiseProduct(b.col(t));
    scale[t] = alpha.col(t).sum();
    if (!(scale[t] >= std::numeric_limits<double>::min()) || !std::isfinite(scale[t]))
      return underflow(t, scale[t]);
    alpha.col(t) /= scale[t];
  }
  // Backward with the same scale factors: β̂_t = A (b_{t+1} ∘ β̂_{t+1}) / c_{t+1}.
  beta.col(T - 1).setOnes();
  Eigen::MatrixXd weighted(N, T);  // b_t ∘ β̂_t / c_t, reused for ξ
  weighted.col(T - 1) = b.col(T - 1) / scale[T - 1];
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    beta.col(t).noalias() = transition * weighted.col(t + 1);
    weighted.col(t) = b.col(t).cwiseProduct(beta.col(t)) / scale[t];
  }
  ForwardBackward out;
  Eigen::MatrixXd gamma = alpha.cwiseProduct(beta);
  for (Eigen::Index t = 0; t < T; ++t) {
    const double s = gamma.col(t).sum();
    if (!(s > 0) || !std::isfinite(s)) return underflow(t, s);
    gamma.col(t) /= s;
  }
  out.state_posteriors = gamma.transpose();
  // Σ_t ξ_t = A ∘ (Σ_t α̂_t (b_{t+1} ∘ β̂_{t+1} / c_{t+1})ᵀ): one matrix product.
  if (T > 1)
    out.transition_counts =
        transition.cwiseProduct(alpha.leftCols(T - 1) * weighted.rightCols(T - 1).transpose());
  else
    out.transition_counts = Eigen::MatrixXd::Zero(N, N);
  if (!out.transition_counts.allFinite()) return underflow(T - 1, 0.0);
  out.log_likelihood = scale.array().log().sum() + frame_max.sum();
  return out;
}

}  // namespace avhmm
