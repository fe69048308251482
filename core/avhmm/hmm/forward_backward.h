// Forward-backward on an ergodic HMM from per-frame state log-likelihoods: the E-step of
// Baum-Welch and the posteriors of HMM inversion (Rabiner 1989, eqs. 18-38).
//
// Two versions of the same recursions:
//   forward_backward_log     every quantity in the log domain (log α, log β, log ξ);
//                            cannot underflow; O(T·N²) exp/log.
//   forward_backward_scaled  per-frame max-shifted emissions and normalised α (scale c_t),
//                            β scaled by the same c_t; matrix products, several times faster.
//                            A frame whose favoured states the transitions rule out is
//                            re-shifted by the predicted state distribution; a frame whose
//                            sum underflows while a state the transitions allow underflowed
//                            (its true value may yet dominate), or what still underflows,
//                            fails, naming the frame and pointing to the log version. A
//                            state lost to underflow while the frame's sum stays in range
//                            is caught by a certificate: the posterior mass underflow can
//                            have moved, Σ_t (ε_f(t)·Σβ̂_t + ε_b(t)·Σα̂_t) / Σ α̂_t β̂_t with ε
//                            the losses below the smallest double (forward_backward.cc),
//                            must stay ≤ 1e-12, else it fails the same way. O(N) a frame.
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

// The same without Σ_t ξ_t (left 0), N² exps per frame fewer: HMM inversion needs only γ.
Result<ForwardBackward> forward_backward_log_posteriors(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                        const Eigen::VectorXd& initial,
                                                        const Eigen::MatrixXd& transition);

// Scaled recursions (faster); fails loudly, with a message pointing to the log version, on
// underflow. Same arguments and results as forward_backward_log (equal to rounding).
Result<ForwardBackward> forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                const Eigen::VectorXd& initial,
                                                const Eigen::MatrixXd& transition);

// The same on emissions some mass was left out of: dropped [T, N], the log of an upper
// bound δ_t(j) of what is missing from b_j(o_t) (pruned mixture components, gaussian.h;
// -Inf: none). It joins the certificate: adding δ_t(j) to b_j(o_t) moves at most
// p̂_t(j) δ_t(j) β̂_t(j) / (c_t Σ_k α̂_t(k) β̂_t(k)) of the posterior mass (p̂_t = Aᵀ α̂_{t-1},
// π at t = 0; the same first-order bound as for the underflow losses), and the sum over t
// must stay ≤ 1e-12, else it fails the same way (the caller then recomputes in full).
Result<ForwardBackward> forward_backward_scaled_pruned(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                       const Eigen::VectorXd& initial,
                                                       const Eigen::MatrixXd& transition,
                                                       const Eigen::MatrixXd& dropped);

// Buffers of forward_backward_scaled, kept by a caller that runs it on many sequences
// (Baum-Welch) so that, once the sizes settle, a call allocates nothing: all scratch, [N, T]
// or [T] (frames are columns), overwritten by every call.
struct ScaledScratch {
  Eigen::MatrixXd offset, shape, linear, alpha, beta, weighted, gamma, transition_transposed;
  Eigen::VectorXd scale, frame_offset, predicted, lost;
};

// forward_backward_scaled (dropped null) or forward_backward_scaled_pruned (dropped [T, N])
// into *out with the caller's scratch: the same numbers and failures.
Status forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission, const Eigen::VectorXd& initial,
                               const Eigen::MatrixXd& transition, const Eigen::MatrixXd* dropped,
                               ScaledScratch* scratch, ForwardBackward* out);

// Scratch and results of forward_backward_scaled_emissions, kept by the caller so that
// repeated E-steps (HMM inversion's EM, streaming windows) allocate nothing once sizes settle.
struct ScaledRecursions {
  Eigen::MatrixXd linear;                 // b_j(o_t) / exp(m_t) [N, T], as the recursions used it
  Eigen::VectorXd frame_offset;           // m_t [T]
  Eigen::MatrixXd alpha;                  // α̂ [N, T], columns sum to 1
  Eigen::VectorXd scale;                  // c_t [T]
  Eigen::VectorXd lost;                   // forward underflow bound ε_f(t) [T] (forward_backward.cc)
  Eigen::VectorXd beta, beta_next, next;  // scratch [N]
  Eigen::MatrixXd transition_transposed;  // Aᵀ [N, N]: the forward pass runs down its columns
  Eigen::MatrixXd state_posteriors;       // γ [N, T]: frames are columns here
  double log_likelihood = 0;              // log P(O | λ)
};

// The scaled recursions for γ and log P(O | λ) only (no ξ), on emissions given as
// b_j(o_t) = shape(j, t) · exp(offset(j, t)), both [N, T], shape ≥ 0 (0 where offset is
// −∞): a state's mixture sum relative to its best component, as HMM inversion has them. The
// backward pass is normalised per frame by its own sum, so it cannot overflow, and either
// pass re-shifts a frame whose favoured states the other side rules out. Fails, naming the
// frame, on a frame or sequence of zero probability, or when α̂_t and β̂_t have no common
// support in double precision (then use forward_backward_log).
Status forward_backward_scaled_emissions(const Eigen::Ref<const Eigen::MatrixXd>& shape,
                                         const Eigen::Ref<const Eigen::MatrixXd>& offset,
                                         const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition,
                                         ScaledRecursions& out);

}  // namespace avhmm
