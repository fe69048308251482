// A noisy → clean feature mapping learnt from parallel recordings (SPLICE, Deng et al.
// 2000): a diagonal Gaussian mixture over the features y as they arrive, each component k
// with a correction b_k learnt from frames whose clean twin x is known:
//   x̂_t = y_t + Σ_k p(k | y_t) b_k,    p(k | y) ∝ w_k N(y; μ_k, diag σ²_k)
//   b_k = Σ_t p(k | y_t) (x_t − y_t) / Σ_t p(k | y_t)
// It sits in the front end after normalisation and before context stacking, frame by frame
// (no look-ahead, so batch and streaming give the same numbers), so the AV-HMM's states,
// trained on clean speech, keep their meaning: noise is taken out of the features instead of
// put into the states (docs/robustness.md). Frames of clean speech are in the fit as their
// own twins, so clean input is left nearly as it is.
//
// Shapes: y, x [T, D]; weights [K], means, variances, offsets [K, D].
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct FeatureMapping {
  Eigen::VectorXd weights;    // [K], > 0, sum 1
  Eigen::MatrixXd means;      // [K, D]
  Eigen::MatrixXd variances;  // [K, D], > 0
  Eigen::MatrixXd offsets;    // [K, D]: b_k

  int components() const { return static_cast<int>(weights.size()); }
  int dim() const { return static_cast<int>(means.cols()); }
};

struct FeatureMappingOptions {
  int components = 64;             // K
  int iterations = 15;             // EM iterations of the mixture over y
  double variance_floor = 1e-3;    // per dimension, in the units of y (normalised cepstra: ≈ 1)
  std::uint64_t seed = 1;          // the initial means are frames drawn from this seed
  // b_k is shrunk towards 0 by the prior count τ: Σ p(k|y)(x − y) / (Σ p(k|y) + τ), so a
  // component few frames reach does not move its frames far.
  double offset_prior_frames = 10;
};

// Fits the mixture on all rows of `noisy` (EM from frames drawn with the seed) and the
// offsets from the pairs: noisy[i] and clean[i] have the same shape, row t of one is row t of
// the other. Fails on no frames, shapes that differ, non-finite entries, fewer frames than
// components, or options out of range.
Result<FeatureMapping> fit_feature_mapping(const std::vector<Eigen::MatrixXd>& noisy,
                                           const std::vector<Eigen::MatrixXd>& clean,
                                           const FeatureMappingOptions& options = {});

// Checks shapes, weights (positive, sum 1), variances (> 0) and finiteness.
Status validate(const FeatureMapping& mapping);

// Every row of x [T, D] in place: x̂_t above.
Status apply_feature_mapping(const FeatureMapping& mapping, Eigen::Ref<Eigen::MatrixXd> x);

// The per-component constants log w_k − ½ Σ_d log(2π σ²_kd) [K], computed once per mapping.
Eigen::VectorXd mapping_log_norms(const FeatureMapping& mapping);

// One frame [D] in place, the same numbers as a row of apply_feature_mapping; `log_norms` is
// mapping_log_norms(mapping), `scratch` [K] the caller's (no allocation or log per frame).
void map_frame(const FeatureMapping& mapping, const Eigen::VectorXd& log_norms, Eigen::Ref<Eigen::VectorXd> frame,
               Eigen::VectorXd& scratch);

}  // namespace avhmm
