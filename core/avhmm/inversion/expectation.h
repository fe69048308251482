// The E and M steps of HMM inversion over a window of frames, shared by batch and streaming
// inversion and by the MMSE estimate.
//
// E: the density of every Gaussian for [o_at; o'_vt] is its audio term (AudioTerms, fixed by
// the audio) plus a K-dimensional visual term; the densities are max-shifted per frame into
// the linear domain relative to their state's best component (one exp per Gaussian and
// frame), summed per state and fed to the scaled forward-backward recursions with the state
// offsets. The component posteriors γ_t(j,m) = γ_t(j) e_jm / b̂_j then need no further exp.
// Should the scaled recursions fail, the window is redone in the log domain.
// M: eq. (7) (eq. (8) for diagonal models, where B = 0 in the conditional means).
// K = 2, the paper's, runs on fixed-size Eigen types; any other K on dynamic ones.
//
// Visual estimates are [K, W] here (one frame per column), the frames [begin, end) of
// `terms` with W = end − begin.
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/forward_backward.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/trajectory.h"

namespace avhmm {

// The E-step's results, kept by the caller as scratch: the sizes follow the window, so
// repeated steps on windows of one size allocate nothing.
struct Expectation {
  Eigen::MatrixXd log_density;     // x_jm,t = log c_jm N_jm(o_t) [N*M, W]
  Eigen::MatrixXd state_offset;    // o_j,t = max_m x_jm,t [N, W] (−∞ for an impossible state)
  Eigen::MatrixXd scaled_density;  // e_jm,t = exp(x_jm,t − o_j,t) [N*M, W]
  Eigen::MatrixXd emission;        // b̂_j,t = Σ_m e_jm,t ∈ [1, M], so b_j(o_t) = b̂_j,t exp(o_j,t) [N, W]
  Eigen::VectorXd component_offset;  // scratch [N*M]
  ScaledRecursions recursions;     // γ [N, W] in recursions.state_posteriors
  double log_likelihood = 0;       // log P(O_a, O'_v | λ, prior) of the window

  // γ_t(j, m) for component c = j*M + m at window frame t.
  double component_posterior(int c, int t, int num_mixtures) const {
    const double b = emission(c / num_mixtures, t);
    return b > 0 ? recursions.state_posteriors(c / num_mixtures, t) * scaled_density(c, t) / b : 0.0;
  }
};

// E-step on frames [begin, end) with `prior` the state distribution at `begin`. visual:
// the window's visual observations [D, W] (with deltas: append_visual_deltas of the track), or a 0-column matrix for the audio alone (MMSE posteriors).
// open_end (models with visual deltas): the window's last frame has no known successor, so
// its deltas are unknown and it counts by the density of its track block alone.
Status expectation_step(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                        const Eigen::Ref<const Eigen::MatrixXd>& visual, const Eigen::VectorXd& prior,
                        Expectation& out, bool open_end = false);

// M-step, eq. (7): o'_vt = [Σ_jm γ_t(j,m) Φ^v_jm]^-1 Σ_jm γ_t(j,m) Φ^v_jm E[o_v | o_at, j, m],
// written into visual [K, W]. Fails, naming the frame, on a singular posterior precision.
Status maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin,
                         const Expectation& expectation, Eigen::Ref<Eigen::MatrixXd> visual);

// The M-step of a model with visual deltas (inversion/trajectory.h): the track [K, W] that
// maximises EM's auxiliary function under o_t = W_t V, by the banded MLPG solve. Fails,
// naming the frame, on a singular system.
struct TrajectoryStep {
  Eigen::MatrixXd precisions;      // P_t [D, D·W]
  Eigen::MatrixXd weighted_means;  // b_t [D, W]
  TrajectoryScratch solve;
};
// open_end as for expectation_step: the last frame constrains its track block only.
Status trajectory_maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin,
                                    const Expectation& expectation, Eigen::Ref<Eigen::MatrixXd> track,
                                    TrajectoryStep& scratch, bool open_end = false);

// Σ_jm γ_t(j,m) E[o_v | o_at, j, m] into visual [K, W]: with the audio-only posteriors, the
// MMSE estimate.
// `visual` has the observation's D rows.
void posterior_mean(const ConditionalModel& model, const AudioTerms& terms, int begin, const Expectation& expectation,
                    Eigen::Ref<Eigen::MatrixXd> visual);

}  // namespace avhmm
