#include "avhmm/hmm/viterbi.h"

#include <cmath>
#include <string>

#include "avhmm/common/log_math.h"
#include "avhmm/hmm/gaussian.h"

namespace avhmm {

Result<ViterbiPath> viterbi(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                            const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition) {
  const Eigen::Index T = log_emission.rows(), N = initial.size();
  if (N == 0 || transition.rows() != N || transition.cols() != N || log_emission.cols() != N)
    return Status::Error("viterbi: log_emission is " + std::to_string(T) + "x" +
                         std::to_string(log_emission.cols()) + ", transition " +
                         std::to_string(transition.rows()) + "x" + std::to_string(transition.cols()) +
                         ", expected [T, N] and [N, N] with N = " + std::to_string(N));
  if (T == 0) return Status::Error("viterbi: no frames");
  if (log_emission.array().isNaN().any()) return Status::Error("viterbi: log_emission has a NaN");
  const auto safe_log = [](double v) { return std::log(v); };  // std::log keeps subnormals
  const Eigen::MatrixXd log_a = transition.unaryExpr(safe_log);
  Eigen::MatrixXd delta(N, T);               // δ_t(j), frames as columns
  Eigen::MatrixXi back(N, T);                // ψ_t(j)
  delta.col(0) = initial.unaryExpr(safe_log) + log_emission.row(0).transpose();
  for (Eigen::Index t = 1; t < T; ++t)
    for (Eigen::Index j = 0; j < N; ++j) {
      double best = kLogZero;
      int arg = 0;
      for (Eigen::Index i = 0; i < N; ++i) {
        const double v = delta(i, t - 1) + log_a(i, j);
        if (v > best) best = v, arg = static_cast<int>(i);
      }
      delta(j, t) = best + log_emission(t, j);
      back(j, t) = arg;
    }
  ViterbiPath path;
  Eigen::Index last;
  path.log_probability = delta.col(T - 1).maxCoeff(&last);
  if (!std::isfinite(path.log_probability))
    return Status::Error("viterbi: no state sequence has non-zero probability");
  path.states.resize(T);
  path.states[T - 1] = static_cast<int>(last);
  for (Eigen::Index t = T - 1; t > 0; --t) path.states[t - 1] = back(path.states[t], t);
  return path;
}

Result<ViterbiPath> viterbi(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  AVHMM_RETURN_IF_ERROR(validate(model));
  if (X.cols() != model.dim())
    return Status::Error("viterbi: features have " + std::to_string(X.cols()) +
                         " dimensions, expected the model's " + std::to_string(model.dim()));
  if (!X.allFinite()) return Status::Error("viterbi: features have a NaN or infinite value");
  auto cache = make_gaussian_cache(model);
  if (!cache.ok()) return cache.status();
  return viterbi(state_log_likelihoods(model, component_log_densities(*cache, X)), model.initial,
                 model.transition);
}

}  // namespace avhmm
