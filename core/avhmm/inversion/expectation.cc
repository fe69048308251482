#include "avhmm/inversion/expectation.h"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "avhmm/common/log_math.h"

namespace avhmm {
namespace {

// log 2^-54: below it a component's share of its state is lost when added to the best's 1.
constexpr double kNegligibleShare = -37.43;

template <int K>
using Vector = Eigen::Matrix<double, K, 1>;
template <int K>
using Matrix = Eigen::Matrix<double, K, K>;

// Adds the visual term log N(o'_vt; E[o_v | o_at, j, m], Σ^v|a) of every component.
template <int K>
void add_visual_log_densities(const ConditionalModel& model, const AudioTerms& terms, int begin,
                              const Eigen::Ref<const Eigen::MatrixXd>& visual, Eigen::MatrixXd& log_density) {
  const int k = model.visual_dim;
  const int num_components = model.num_components();
  Vector<K> residual(k), weighted(k);
  for (Eigen::Index t = 0; t < visual.cols(); ++t) {
    const Eigen::Map<const Vector<K>> estimate(visual.col(t).data(), k);
    const double* means = terms.conditional_means.col(begin + t).data();
    for (int c = 0; c < num_components; ++c) {
      const Eigen::Map<const Matrix<K>> precision(model.visual_precisions.col(static_cast<Eigen::Index>(c) * k).data(), k, k);
      residual = estimate - Eigen::Map<const Vector<K>>(means + static_cast<Eigen::Index>(c) * k, k);
      weighted.noalias() = precision * residual;
      log_density(c, t) += model.visual_log_normalizers[c] - 0.5 * residual.dot(weighted);
    }
  }
}

template <int K>
Status precision_weighted_update(const ConditionalModel& model, const AudioTerms& terms, int begin,
                                 const Expectation& e, Eigen::Ref<Eigen::MatrixXd> visual) {
  const int k = model.visual_dim;
  const int num_mixtures = model.num_mixtures;
  Matrix<K> precision(k, k);
  Vector<K> weighted(k), projected(k);
  Eigen::LLT<Matrix<K>> llt(k);
  for (Eigen::Index t = 0; t < visual.cols(); ++t) {
    precision.setZero();
    weighted.setZero();
    const double* means = terms.conditional_means.col(begin + t).data();
    for (int j = 0; j < model.num_states; ++j) {
      const double b = e.emission(j, t);
      const double state_posterior = e.recursions.state_posteriors(j, t);
      if (b == 0 || state_posterior == 0) continue;
      const double per_share = state_posterior / b;
      for (int c = j * num_mixtures; c < (j + 1) * num_mixtures; ++c) {
        const double r = per_share * e.scaled_density(c, t);
        if (r == 0) continue;
        const Eigen::Map<const Matrix<K>> phi(model.visual_precisions.col(static_cast<Eigen::Index>(c) * k).data(), k, k);
        precision.noalias() += r * phi;
        projected.noalias() = phi * Eigen::Map<const Vector<K>>(means + static_cast<Eigen::Index>(c) * k, k);
        weighted.noalias() += r * projected;
      }
    }
    llt.compute(precision);
    if (llt.info() != Eigen::Success) {
      return Status::Error("inversion: frame " + std::to_string(begin + t) + " has a singular posterior precision");
    }
    Eigen::Map<Vector<K>>(visual.col(t).data(), k) = llt.solve(weighted);
  }
  return Status::Ok();
}

// The window again in the log domain, for when the scaled recursions fail: log b_j is exact
// from the state offsets, and e_jm / b̂_j stays each component's share of its state.
Status log_domain_expectation(const ConditionalModel& model, const Eigen::VectorXd& prior, Expectation& out) {
  const Eigen::Index width = out.emission.cols();
  Eigen::MatrixXd state_ll(width, model.num_states);  // [W, N]
  for (Eigen::Index t = 0; t < width; ++t) {
    for (int j = 0; j < model.num_states; ++j) {
      const double b = out.emission(j, t);
      state_ll(t, j) = b > 0 ? out.state_offset(j, t) + std::log(b) : kLogZero;
    }
  }
  auto fb = forward_backward_log_posteriors(state_ll, prior, model.transition);
  if (!fb.ok()) return fb.status();
  out.recursions.state_posteriors = fb->state_posteriors.transpose();
  out.log_likelihood = fb->log_likelihood;
  return Status::Ok();
}

}  // namespace

Status expectation_step(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                        const Eigen::Ref<const Eigen::MatrixXd>& visual, const Eigen::VectorXd& prior,
                        Expectation& out, bool open_end) {
  assert(begin >= 0 && begin < end && end <= terms.num_frames());
  assert(visual.cols() == 0 || (visual.cols() == end - begin && visual.rows() == model.visual_dim));
  const int width = end - begin;
  const int num_mixtures = model.num_mixtures;
  out.log_density = terms.weighted_audio_log_density.middleCols(begin, width);
  if (visual.cols() > 0) {
    if (model.visual_dim == 2) {
      add_visual_log_densities<2>(model, terms, begin, visual, out.log_density);
    } else {
      add_visual_log_densities<Eigen::Dynamic>(model, terms, begin, visual, out.log_density);
    }
    if (open_end && model.visual_deltas > 0) {
      const Eigen::Index t = width - 1, k = model.track_dim(), d = model.visual_dim;
      const auto means = terms.conditional_means.col(begin + t);
      const auto estimate = visual.col(t).head(k);
      for (int c = 0; c < model.num_components(); ++c) {
        const auto precision = model.static_precisions.middleCols(static_cast<Eigen::Index>(c) * k, k);
        const Eigen::VectorXd residual = estimate - means.segment(static_cast<Eigen::Index>(c) * d, k);
        out.log_density(c, t) = terms.weighted_audio_log_density(c, begin + t) + model.static_log_normalizers[c] -
                                0.5 * residual.dot(precision * residual);
      }
    }
  }
  const int num_components = model.num_components();
  out.scaled_density.resize(num_components, width);
  out.emission.resize(model.num_states, width);
  out.state_offset.resize(model.num_states, width);
  out.component_offset.resize(num_components);
  for (int t = 0; t < width; ++t) {
    // Plain loops over each state's M values: Eigen's reductions cost more than the work here.
    const double* x = out.log_density.col(t).data();
    double* shift = out.component_offset.data();
    for (int j = 0; j < model.num_states; ++j) {
      const double* xj = x + j * num_mixtures;
      double peak = xj[0];
      for (int m = 1; m < num_mixtures; ++m) peak = std::max(peak, xj[m]);
      out.state_offset(j, t) = peak;
      // An impossible state (every component −∞) is shifted by 0: its exps give 0, not NaN.
      for (int m = 0; m < num_mixtures; ++m) shift[j * num_mixtures + m] = peak == kLogZero ? 0.0 : peak;
    }
    // Scalar std::exp: Eigen's packet exp is several times slower without SSE4.1. Each
    // state's best component (d = 0, exp 1) skips the call, and so do components whose
    // share of their state is below 2^-54 (d < −37.43): added to the best's 1 they move the
    // state's sum by rounding at most, and in the M-step they weigh < 1e-16 of the posterior.
    double* e = out.scaled_density.col(t).data();
    for (int c = 0; c < num_components; ++c) {
      const double d = x[c] - shift[c];
      e[c] = d == 0 ? 1.0 : d > kNegligibleShare ? std::exp(d) : 0.0;
    }
    for (int j = 0; j < model.num_states; ++j) {
      double sum = 0;
      for (int m = 0; m < num_mixtures; ++m) sum += e[j * num_mixtures + m];
      out.emission(j, t) = sum;
    }
  }
  if (forward_backward_scaled_emissions(out.emission, out.state_offset, prior, model.transition, out.recursions).ok()) {
    out.log_likelihood = out.recursions.log_likelihood;
    return Status::Ok();
  }
  return log_domain_expectation(model, prior, out);
}

Status maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin,
                         const Expectation& expectation, Eigen::Ref<Eigen::MatrixXd> visual) {
  assert(visual.rows() == model.visual_dim && visual.cols() == expectation.emission.cols());
  if (model.visual_dim == 2) return precision_weighted_update<2>(model, terms, begin, expectation, visual);
  return precision_weighted_update<Eigen::Dynamic>(model, terms, begin, expectation, visual);
}

Status trajectory_maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin,
                                    const Expectation& e, Eigen::Ref<Eigen::MatrixXd> track, TrajectoryStep& scratch,
                                    bool open_end) {
  const int d = model.visual_dim;
  const Eigen::Index width = e.emission.cols();
  assert(track.rows() == model.track_dim() && track.cols() == width);
  scratch.precisions.setZero(d, d * width);
  scratch.weighted_means.setZero(d, width);
  for (Eigen::Index t = 0; t < width; ++t) {
    auto precision = scratch.precisions.middleCols(t * d, d);
    auto weighted = scratch.weighted_means.col(t);
    const auto means = terms.conditional_means.col(begin + t);
    const bool track_only = open_end && t == width - 1;
    const int k = model.track_dim();
    for (int c = 0; c < model.num_components(); ++c) {
      const double r = e.component_posterior(c, static_cast<int>(t), model.num_mixtures);
      if (r == 0) continue;
      if (track_only) {  // the deltas' rows stay 0: nothing constrains them
        const auto phi = model.static_precisions.middleCols(static_cast<Eigen::Index>(c) * k, k);
        precision.topLeftCorner(k, k) += r * phi;
        weighted.head(k).noalias() += r * (phi * means.segment(static_cast<Eigen::Index>(c) * d, k));
        continue;
      }
      const auto phi = model.visual_precisions.middleCols(static_cast<Eigen::Index>(c) * d, d);
      precision += r * phi;
      weighted.noalias() += r * (phi * means.segment(static_cast<Eigen::Index>(c) * d, d));
    }
  }
  const Status solved =
      solve_trajectory(scratch.precisions, scratch.weighted_means, model.visual_deltas, track, scratch.solve);
  if (solved.ok() || begin == 0) return solved;
  return Status::Error(solved.message() + " (window from frame " + std::to_string(begin) + ")");
}

void posterior_mean(const ConditionalModel& model, const AudioTerms& terms, int begin, const Expectation& expectation,
                    Eigen::Ref<Eigen::MatrixXd> visual) {
  const int k = model.visual_dim;
  assert(visual.rows() == k && visual.cols() == expectation.emission.cols());
  visual.setZero();
  for (Eigen::Index t = 0; t < visual.cols(); ++t) {
    const auto means = terms.conditional_means.col(begin + t);
    for (int c = 0; c < model.num_components(); ++c) {
      const double r = expectation.component_posterior(c, static_cast<int>(t), model.num_mixtures);
      if (r != 0) visual.col(t).noalias() += r * means.segment(static_cast<Eigen::Index>(c) * k, k);
    }
  }
}

}  // namespace avhmm
