#include "avhmm/inversion/invert_batch.h"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "avhmm/common/log_math.h"
#include "avhmm/common/random.h"
#include "avhmm/hmm/forward_backward.h"

namespace avhmm {
namespace {

// Posterior of each component at each frame: γ_t(j) · c_jm N_jm(o_t) / b_j(o_t) [T, N*M].
Eigen::MatrixXd component_posteriors(const Eigen::MatrixXd& state_posteriors, const Eigen::MatrixXd& component,
                                     const Eigen::MatrixXd& state_log_likelihood, int num_mixtures) {
  Eigen::MatrixXd out(component.rows(), component.cols());
  for (Eigen::Index c = 0; c < component.cols(); ++c) {
    const Eigen::Index j = c / num_mixtures;
    out.col(c) = state_posteriors.col(j).array() * (component.col(c) - state_log_likelihood.col(j)).array().exp();
  }
  return out;
}

// o_t = [Σ_c r_tc Φ_c]^-1 Σ_c r_tc Φ_c E_tc for frames [begin, end) (eq. 7 / eq. 8).
Status precision_weighted_update(const ConditionalModel& model, const AudioTerms& terms, int begin,
                                 const Eigen::MatrixXd& posteriors, Eigen::MatrixXd& visual) {
  const int k = model.visual_dim;
  Eigen::MatrixXd precision(k, k);
  Eigen::VectorXd weighted(k);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  for (Eigen::Index t = 0; t < visual.rows(); ++t) {
    precision.setZero();
    weighted.setZero();
    for (Eigen::Index c = 0; c < posteriors.cols(); ++c) {
      const double r = posteriors(t, c);
      if (r == 0) continue;
      const Eigen::MatrixXd& phi = model.components[c].visual_precision;
      precision.noalias() += r * phi;
      weighted.noalias() += r * (phi * terms.conditional_means.row(begin + t).segment(c * k, k).transpose());
    }
    llt.compute(precision);
    if (llt.info() != Eigen::Success) {
      return Status::Error("inversion: frame " + std::to_string(begin + t) + " has a singular posterior precision");
    }
    visual.row(t) = llt.solve(weighted).transpose();
  }
  return Status::Ok();
}

// The scaled recursions are several times faster; the log-domain ones cannot underflow.
Result<ForwardBackward> posteriors_of(const Eigen::MatrixXd& state_ll, const Eigen::VectorXd& prior,
                                      const Eigen::MatrixXd& transition) {
  auto scaled = forward_backward_scaled(state_ll, prior, transition);
  if (scaled.ok()) return scaled;
  return forward_backward_log(state_ll, prior, transition);
}

}  // namespace

void joint_log_densities(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                         const Eigen::Ref<const Eigen::MatrixXd>& visual, Eigen::MatrixXd& component_log_density,
                         Eigen::MatrixXd& state_log_likelihood) {
  const int k = model.visual_dim;
  const int num_components = static_cast<int>(model.components.size());
  component_log_density = terms.weighted_audio_log_density.middleRows(begin, end - begin);
  Eigen::VectorXd residual(k), weighted(k);  // scratch: no allocation in the loop
  for (int t = 0; t < end - begin; ++t) {
    for (int c = 0; c < num_components; ++c) {
      const ConditionalGaussian& g = model.components[c];
      residual = visual.row(t).transpose() - terms.conditional_means.row(begin + t).segment(c * k, k).transpose();
      weighted.noalias() = g.visual_precision * residual;
      component_log_density(t, c) += g.visual_log_normalizer - 0.5 * residual.dot(weighted);
    }
  }
  state_log_likelihood = state_log_sum(model, component_log_density);
}

Result<Eigen::MatrixXd> mmse_from_audio(const ConditionalModel& model, const AudioTerms& terms, double* log_likelihood) {
  const Eigen::MatrixXd& component = terms.weighted_audio_log_density;
  const Eigen::MatrixXd state_ll = state_log_sum(model, component);
  auto fb = posteriors_of(state_ll, model.initial, model.transition);
  if (!fb.ok()) return fb.status();
  if (log_likelihood) *log_likelihood = fb->log_likelihood;
  const Eigen::MatrixXd posteriors = component_posteriors(fb->state_posteriors, component, state_ll, model.num_mixtures);
  const int k = model.visual_dim;
  Eigen::MatrixXd visual = Eigen::MatrixXd::Zero(terms.num_frames(), k);
  for (Eigen::Index c = 0; c < posteriors.cols(); ++c) {
    visual.array() += terms.conditional_means.middleCols(c * k, k).array().colwise() * posteriors.col(c).array();
  }
  return visual;
}

Result<Eigen::MatrixXd> initial_visual_estimate(const ConditionalModel& model, const AudioTerms& terms,
                                                const InversionOptions& options) {
  if (options.init == InversionInit::kAudio) return mmse_from_audio(model, terms);
  // Around the model's visual means: mean and spread of μ^v over states (weighted by π is
  // not meaningful for an ergodic model, so states count equally), plus unit floor.
  const Eigen::VectorXd mean = model.state_visual_means.colwise().mean().transpose();
  Eigen::VectorXd spread =
      ((model.state_visual_means.rowwise() - mean.transpose()).array().square().colwise().mean()).sqrt().transpose();
  for (Eigen::Index i = 0; i < spread.size(); ++i) {
    if (!(spread[i] > 0)) spread[i] = 1.0;
  }
  Random random(options.seed);  // portable: native and wasm draw the same numbers
  Eigen::MatrixXd visual(terms.num_frames(), model.visual_dim);
  for (Eigen::Index t = 0; t < visual.rows(); ++t) {
    for (Eigen::Index i = 0; i < visual.cols(); ++i) visual(t, i) = mean[i] + spread[i] * random.normal();
  }
  return visual;
}

Result<InversionResult> invert_window(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                                      const Eigen::VectorXd& prior, Eigen::MatrixXd visual,
                                      const InversionOptions& options) {
  assert(begin >= 0 && begin < end && end <= terms.num_frames());
  assert(visual.rows() == end - begin && visual.cols() == model.visual_dim);
  if (options.max_iterations < 0) return Status::Error("inversion: max_iterations must be >= 0");
  InversionResult result;
  Eigen::MatrixXd component, state_ll;
  for (int iteration = 0;; ++iteration) {
    joint_log_densities(model, terms, begin, end, visual, component, state_ll);
    auto fb = posteriors_of(state_ll, prior, model.transition);
    if (!fb.ok()) return fb.status();
    result.log_likelihoods.push_back(fb->log_likelihood);
    if (iteration == options.max_iterations || result.converged) break;
    const Eigen::MatrixXd posteriors = component_posteriors(fb->state_posteriors, component, state_ll, model.num_mixtures);
    Eigen::MatrixXd updated = visual;
    AVHMM_RETURN_IF_ERROR(precision_weighted_update(model, terms, begin, posteriors, updated));
    const double moved = (updated - visual).cwiseAbs().maxCoeff();
    visual = std::move(updated);
    result.iterations = iteration + 1;
    result.converged = moved <= options.tolerance;
  }
  result.visual = std::move(visual);
  return result;
}

Result<InversionResult> invert_batch(const ConditionalModel& model, const AudioTerms& terms,
                                     const InversionOptions& options) {
  auto initial = initial_visual_estimate(model, terms, options);
  if (!initial.ok()) return initial.status();
  return invert_window(model, terms, 0, terms.num_frames(), model.initial, std::move(initial).value(), options);
}

}  // namespace avhmm
