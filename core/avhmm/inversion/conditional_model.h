// The AV-HMM rewritten for inversion: every Gaussian (j, m) as an audio marginal times a
// visual conditional, log N([o_a; o_v]) = log N(o_a; μ^a, Σ^a) + log N(o_v; E[o_v|o_a], Σ^v|a)
// (exact: a joint Gaussian factored into marginal and conditional). The audio term and the conditional means depend on the
// audio only, so they are computed once per utterance (AudioTerms); each EM iteration of
// HMM inversion then needs only K-dimensional work per Gaussian and frame.
//
//   E[o_v | o_a] = μ^v + B (o_a − μ^a),   B = Σ^va (Σ^a)^-1,   Σ^v|a = Σ^v − B Σ^av
//   Φ^v (the visual block of Σ^-1) = (Σ^v|a)^-1
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/gaussian_projection.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

struct ConditionalGaussian {
  Eigen::VectorXd audio_mean;          // μ^a [Da]
  double audio_log_normalizer = 0;     // −½ (Da log 2π + log |Σ^a|)
  Eigen::VectorXd visual_mean;         // μ^v [K]
  // Full models: [L⁻¹; B] with L the Cholesky factor of Σ^a and B the regression, as the
  // distance kernel reads them (gaussian_projection.h). Diagonal models (B = 0) use the
  // ConditionalModel's audio_* matrices instead.
  GaussianProjection audio_projection;
};

struct ConditionalModel {
  CovarianceType covariance_type = CovarianceType::kFull;
  int num_states = 0;
  int num_mixtures = 0;
  int audio_dim = 0;
  int visual_dim = 0;              // the observation's visual block, (1 + visual_deltas)·K
  int visual_deltas = 0;           // AvHmm::visual_deltas
  int track_dim() const { return visual_dim / (1 + visual_deltas); }  // K, what inversion estimates
  Eigen::VectorXd initial;         // π [N]
  Eigen::MatrixXd transition;      // A [N, N]
  Eigen::MatrixXd log_weights;     // log c [N, M]
  std::vector<ConditionalGaussian> components;  // [N*M], component (j, m) at j*M + m
  // The visual residual of every component side by side, as the EM loops read them per
  // frame: Φ^v = (Σ^v|a)^-1 of component c in columns [c*K, (c+1)*K) [K, N*M*K], and
  // −½ (K log 2π + log |Σ^v|a|) [N*M].
  Eigen::MatrixXd visual_precisions;
  Eigen::VectorXd visual_log_normalizers;
  // Models with visual deltas only: the same for the track's block alone, (Σ^v|a_ss)^-1
  // [K, N*M*K] and its normaliser [N*M] — the density of a frame whose deltas are unknown
  // (the newest frame of a streaming window, whose successor has not arrived).
  Eigen::MatrixXd static_precisions;
  Eigen::VectorXd static_log_normalizers;
  // Diagonal models only: log c + log N(o_a; μ^a, Σ^a) of every component as one quadratic in
  // o_a, −½ Σ_d o_d² / σ_d² + Σ_d o_d μ_d / σ_d² + constant, so that the audio terms of an
  // utterance are two matrix products: 1/σ² and μ/σ² [N*M, Da], the constants [N*M].
  Eigen::MatrixXd audio_inverse_variances;
  Eigen::MatrixXd audio_scaled_means;
  Eigen::VectorXd audio_constants;
  // Mixture-weighted visual mean of each state, Σ_m c_jm μ^v_jm [N, K] (Viterbi baseline).
  Eigen::MatrixXd state_visual_means;
  int num_components() const { return static_cast<int>(components.size()); }
};

// Fails when a joint covariance (or its audio block / visual residual) is not positive
// definite, naming the component, or when the audio/visual split is out of range.
Result<ConditionalModel> make_conditional_model(const AvHmm& model);

// What the audio of one utterance fixes for inversion. Frames are columns, so that one
// frame's values for every Gaussian are contiguous for the EM loops.
struct AudioTerms {
  // log c_jm + log N(o_at; μ^a_jm, Σ^a_jm) [N*M, T]
  Eigen::MatrixXd weighted_audio_log_density;
  // E[o_v | o_at, j, m], component c in rows [c*K, (c+1)*K) [N*M*K, T]
  Eigen::MatrixXd conditional_means;
  int num_frames() const { return static_cast<int>(weighted_audio_log_density.cols()); }
};

// audio: [T, Da] stacked (and normalised) audio features. Fails on a dimension mismatch or
// a non-finite value, naming the frame.
Result<AudioTerms> compute_audio_terms(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& audio,
                                       ProjectionKernel kernel = fastest_projection_kernel());

// The same into frames [first_frame, first_frame + T) of `terms`, which must have the
// model's row counts and room for them (streaming inversion's window). With full
// covariances a frame's terms do not depend on how many frames are computed with it; the
// diagonal models' matrix products round one frame differently from many (~1e-16
// relative). `kernel` (supported by this CPU) chooses the full-covariance distance kernel.
Status compute_audio_terms_at(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& audio,
                              AudioTerms& terms, Eigen::Index first_frame,
                              ProjectionKernel kernel = fastest_projection_kernel());

// log Σ_m exp(x_{jm,t}) over each state's M rows: component log densities (weights
// included) [N*M, T] → state log-likelihoods log b_j(o_t) [T, N].
Eigen::MatrixXd state_log_sum(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& component);

}  // namespace avhmm
