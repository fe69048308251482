// Gaussian densities of a GmmHmm's components, from precomputed Cholesky factors, and the
// model validation every consumer (training, the model loader, inversion) relies on.
//
//   log N(o; μ, Σ) = -½ (D log 2π + log|Σ| + ‖L⁻¹(o - μ)‖²),   Σ = L Lᵀ
//
// Full covariances: ‖L⁻¹(o - μ)‖² per component over all frames by the kernel of
// gaussian_projection.h (L⁻¹ from a triangular solve once per model update). Diagonal: the
// quadratic form expanded as o²·(1/σ²) - 2 o·(μ/σ²) + μ²·(1/σ²), i.e. two matrix products
// over all components at once.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/gaussian_projection.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

// Per-component factors of a GmmHmm, built once per model update.
struct GaussianCache {
  CovarianceType covariance_type = CovarianceType::kFull;
  Eigen::MatrixXd means;                  // μ [N*M, D] (copied from the model)
  std::vector<GaussianProjection> projections;  // full: L⁻¹ (Σ = L Lᵀ) and μ [N*M]; diagonal: empty
  ProjectionKernel kernel = ProjectionKernel::kPortable;  // full: which kernel computes the distances
  Eigen::MatrixXd inverse_variances;      // diagonal: 1/σ² [N*M, D]; full: empty
  Eigen::VectorXd log_determinants;       // log|Σ_jm| [N*M]

  int num_components() const { return static_cast<int>(means.rows()); }
  int dim() const { return static_cast<int>(means.cols()); }
};

// Factors every Σ_jm; fails, naming the component, when one is not positive definite or
// (diagonal) has a non-positive variance. Shapes are assumed valid (see validate()).
// `kernel` must be supported by this CPU.
Result<GaussianCache> make_gaussian_cache(const GmmHmm& model,
                                          ProjectionKernel kernel = fastest_projection_kernel());

// log N(o_t; μ_k, Σ_k) for every frame and component, no mixture weights: [T, N*M].
// X: frames [T, D] with D = cache.dim().
Eigen::MatrixXd component_log_densities(const GaussianCache& cache,
                                        const Eigen::Ref<const Eigen::MatrixXd>& X);

// log b_j(o_t) = log Σ_m c_jm N(o_t; μ_jm, Σ_jm) [T, N] from component_log_densities
// [T, N*M]. A zero weight contributes nothing (log 0 = -Inf).
Eigen::MatrixXd state_log_likelihoods(const GmmHmm& model,
                                      const Eigen::Ref<const Eigen::MatrixXd>& component_log_densities);

// Checks shapes, finiteness, probabilities (non-negative, summing to 1 within 1e-6),
// symmetric positive-definite covariances and, for diagonal models, zero off-diagonals.
// The message names the field, e.g. "transition row 2 sums to 0.93, expected 1".
Status validate(const GmmHmm& model);

}  // namespace avhmm
