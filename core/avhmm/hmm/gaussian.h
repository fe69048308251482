// Gaussian densities of a GmmHmm's components, from precomputed Cholesky factors, and the
// model validation every consumer (training, the model loader, inversion) relies on.
//
//   log N(o; μ, Σ) = -½ (D log 2π + log|Σ| + ‖L⁻¹(o - μ)‖²),   Σ = L Lᵀ
//
// Full covariances: ‖L⁻¹(o - μ)‖² per component over all frames by the kernel of
// gaussian_projection.h (L⁻¹ from a triangular solve once per model update). Diagonal: the
// quadratic form expanded as o²·(1/σ²) - 2 o·(μ/σ²) + μ²·(1/σ²), i.e. one [o², o] × [a; b]
// product over all components at once (diagonal_kernels.h).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/diagonal_kernels.h"
#include "avhmm/hmm/gaussian_projection.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

// Per-component factors of a GmmHmm, built once per model update.
struct GaussianCache {
  CovarianceType covariance_type = CovarianceType::kFull;
  Eigen::MatrixXd means;                  // μ [N*M, D] (copied from the model)
  std::vector<GaussianProjection> projections;  // full: L⁻¹ (Σ = L Lᵀ) and μ [N*M]; diagonal: empty
  ProjectionKernel kernel = ProjectionKernel::kPortable;  // which kernel computes the densities
  Eigen::MatrixXd inverse_variances;      // diagonal: 1/σ² [N*M, D]; full: empty
  DiagonalDensityWeights diagonal;        // diagonal: the density kernel's [a; b] and constants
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

// component_log_densities for Baum-Welch's E-step, full covariances, with components
// pruned where the frame's best makes them negligible: -Inf instead of log N(o_t; μ_k, Σ_k)
// where a partial sum of ‖L⁻¹(o − μ)‖² (project_tile_rows; a lower bound of it) puts the
// weighted log-likelihood ℓ_k(t) = log c_k + log N_k(o_t) more than `beam` below that of the
// frame's reference component. Every pair is computed to row 24; each frame's reference (the
// hint *best_components[t] when the caller gives one of size T, else the component the first
// rows favour) in full; the others range by range of rows, stopping at the first checkpoint
// that bounds them out (frames regrouped into tiles of 8 per component between ranges). So a
// pair is -Inf exactly where its full distance exceeds the limit that ℓ_k(t) < ℓ_ref(t) − beam
// puts on it (ref: the frame's reference), whatever the checkpoints.
// Zero-weight components are always -Inf (exactly what they contribute).
//
// A beam on the emissions alone does not bound the posteriors of an HMM (the transitions
// can favour a state whose emission is e^-beam less likely), so the caller must certify the
// result: *dropped [T, N] receives, per frame and state, an upper bound of log Σ_m c_jm
// N_jm(o_t) over the pruned components (-Inf where none was pruned), which
// forward_backward_scaled_pruned turns into a bound on the posterior mass the pruning can have
// moved (its certificate; forward_backward.h), failing when it is > 1e-12. Which pairs are
// pruned depends on the reference (so on the hint) but not on the kernel; a density that is
// computed has the bits component_log_densities gives it. beam = +Inf: no pruning
// (= component_log_densities); diagonal models are not pruned. *pruned (may be null) gets the
// number of (frame, component) pairs at -Inf. best_components (may be null): on return, each
// frame's component of the highest computed ℓ, the hint for the next call on these frames
// (Baum-Welch's next iteration: the best changes little between iterations). columns (may be
// null): Xᵀ [D, T], the layout the tiles gather from, if the caller keeps one.
Eigen::MatrixXd pruned_component_log_densities(const GmmHmm& model, const GaussianCache& cache,
                                               const Eigen::Ref<const Eigen::MatrixXd>& X, double beam,
                                               Eigen::MatrixXd* dropped, long* pruned,
                                               std::vector<int>* best_components = nullptr,
                                               const Eigen::Ref<const Eigen::MatrixXd>* columns = nullptr);

// log b_j(o_t) = log Σ_m c_jm N(o_t; μ_jm, Σ_jm) [T, N] from component_log_densities
// [T, N*M]. A zero weight contributes nothing (log 0 = -Inf).
Eigen::MatrixXd state_log_likelihoods(const GmmHmm& model,
                                      const Eigen::Ref<const Eigen::MatrixXd>& component_log_densities);
// The same into *out (resized to [T, N]; repeated calls of one size allocate nothing).
void state_log_likelihoods(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& component_log_densities,
                           Eigen::MatrixXd* out);

// Checks shapes, finiteness, probabilities (non-negative, summing to 1 within 1e-6),
// symmetric positive-definite covariances and, for diagonal models, zero off-diagonals.
// The message names the field, e.g. "transition row 2 sums to 0.93, expected 1".
Status validate(const GmmHmm& model);

}  // namespace avhmm
