// Forward-backward on an ergodic HMM from per-frame state log-likelihoods: the E-step of
// Baum-Welch and the posteriors of HMM inversion (Rabiner 1989, eqs. 18-38).
//
// Two versions of the same recursions:
//   forward_backward_log     every quantity in the log domain (log α, log β, log ξ);
//                            cannot underflow; O(T·N²) exp/log.
//   forward_backward_scaled  per-frame max-shifted emissions and normalised α (scale c_t),
//                            β scaled by the same c_t; matrix products, several times faster.
//                            Fails, naming the frame and pointing to the log version, when a
//                            scale factor underflows (possible with near-zero transitions).
// Both give γ [T, N], Σ_t ξ_t [N, N] and log P(O | λ).
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct ForwardBackward {
  Eigen::MatrixXd state_posteriors;   // γ [T, N], rows sum to 1
  Eigen::MatrixXd transition_counts;  // Σ_t ξ_t(i,j) [N, N] (expected transitions)
  double log_likelihood = 0;          // log P(O | λ)
};

// Log-domain recursions on per-frame state log-likelihoods log b_j(o_t) [T, N].
// initial π [N], transition A [N, N] (probabilities, zeros allowed). Fails on mismatched
// shapes, T = 0, a NaN / +Inf log-likelihood, or a sequence of zero probability.
Result<ForwardBackward> forward_backward_log(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                             const Eigen::VectorXd& initial,
                                             const Eigen::MatrixXd& transition);

// Scaled recursions (faster); fails loudly, with a message pointing to the log version, on
// underflow. Same arguments and results as forward_backward_log (equal to rounding).
Result<ForwardBackward> forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                const Eigen::VectorXd& initial,
                                                const Eigen::MatrixXd& transition);

}  // namespace avhmm
