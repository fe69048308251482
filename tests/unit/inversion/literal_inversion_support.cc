#include "inversion/literal_inversion_support.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "avhmm/hmm/forward_backward.h"

namespace avhmm::test {
namespace {

double log_gaussian(const Eigen::VectorXd& x, const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance) {
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  const Eigen::VectorXd z = llt.matrixL().solve(x - mean);
  const double log_det = 2.0 * Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
  return -0.5 * (x.size() * std::log(2.0 * M_PI) + log_det + z.squaredNorm());
}

}  // namespace

LiteralInversion invert_literally(const AvHmm& model, const Eigen::MatrixXd& audio,
                                  const Eigen::MatrixXd& initial_visual, int iterations) {
  const GmmHmm& hmm = model.hmm;
  const int da = model.audio_dim, k = model.visual_dim();
  const int n = hmm.num_states(), m = hmm.num_mixtures(), c_count = hmm.num_components();
  const int frames = static_cast<int>(audio.rows());
  std::vector<Eigen::MatrixXd> precision(c_count);
  for (int c = 0; c < c_count; ++c) precision[c] = hmm.covariances[c].inverse();  // Φ, literally

  LiteralInversion out;
  out.visual = initial_visual;
  for (int iteration = 0; iteration <= iterations; ++iteration) {
    Eigen::MatrixXd component(frames, c_count), state(frames, n);
    for (int t = 0; t < frames; ++t) {
      Eigen::VectorXd o(da + k);
      o << audio.row(t).transpose(), out.visual.row(t).transpose();
      for (int c = 0; c < c_count; ++c) {
        component(t, c) = std::log(hmm.weights(c / m, c % m)) +
                          log_gaussian(o, hmm.means.row(c).transpose(), hmm.covariances[c]);
      }
      for (int j = 0; j < n; ++j) {
        const Eigen::VectorXd block = component.row(t).segment(j * m, m).transpose();
        state(t, j) = block.maxCoeff() + std::log((block.array() - block.maxCoeff()).exp().sum());
      }
    }
    auto fb = forward_backward_log(state, hmm.initial, hmm.transition);
    out.log_likelihoods.push_back(fb->log_likelihood);
    if (iteration == iterations) break;
    for (int t = 0; t < frames; ++t) {
      Eigen::MatrixXd lhs = Eigen::MatrixXd::Zero(k, k);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k);
      for (int c = 0; c < c_count; ++c) {
        const double gamma = fb->state_posteriors(t, c / m) * std::exp(component(t, c) - state(t, c / m));
        const Eigen::MatrixXd phi_v = precision[c].bottomRightCorner(k, k);
        const Eigen::MatrixXd phi_va = precision[c].bottomLeftCorner(k, da);
        const Eigen::VectorXd mu_a = hmm.means.row(c).head(da).transpose();
        const Eigen::VectorXd mu_v = hmm.means.row(c).tail(k).transpose();
        lhs += gamma * phi_v;
        rhs += gamma * (phi_v * mu_v - phi_va * (audio.row(t).transpose() - mu_a));  // eq. (7)
      }
      out.visual.row(t) = (lhs.inverse() * rhs).transpose();
    }
  }
  return out;
}

}  // namespace avhmm::test
