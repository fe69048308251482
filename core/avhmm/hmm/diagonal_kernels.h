// The two dense loops of diagonal-covariance Baum-Welch, as kernels with a portable and an
// AVX2+FMA body chosen at run time (ProjectionKernel, gaussian_projection.h), because the
// default build's Eigen is compiled for SSE2 only and must stay so (one set of flags for
// every translation unit that instantiates Eigen's templates):
//
//   densities      log N(o_t; μ_k, σ²_k) = c_k + Σ_d (a_kd o_td² + b_kd o_td),
//                  a = −1/(2σ²), b = μ/σ², c_k = −½ (Σ_d μ²_kd/σ²_kd + log|Σ_k| + D log 2π):
//                  [o², o] [T, 2D] times [a; b] [2D, K], tiled 16 (AVX-512), 8 (AVX2) or 4
//                  frames × 4 components, d ascending (AVX-512: AVX2's bits).
//   accumulation   s_k += γ_t(k) [x_t, x_t²] [2D] over the (frame, component) pairs whose
//                  posterior passed a threshold: the posteriors of a diagonal model are nearly
//                  hard, so they come as a sparse list per frame (not a [K, T] × [T, 2D]
//                  product), and each frame is read once for all of its pairs, x² on the fly.
//
// Both bodies do the same operations in the same order; they differ only by FMA's single
// rounding (~1e-16 relative), and the portable body gives the same bits on every target.
// Inputs are finite (the callers check); no fast-math.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/hmm/gaussian_projection.h"

namespace avhmm {

// [a; b] packed for the density kernel, from μ, 1/σ² [K, D] and log|Σ_k| [K].
struct DiagonalDensityWeights {
  int num_components = 0;  // K
  int dim = 0;             // D
  // a_kd at packed[(2d) K4 + k], b_kd at packed[(2d+1) K4 + k], K4 = K rounded up to 4 (zeros).
  Eigen::VectorXd packed;
  Eigen::VectorXd constant;  // c_k [K]
};

DiagonalDensityWeights make_diagonal_density_weights(const Eigen::MatrixXd& means,
                                                     const Eigen::MatrixXd& inverse_variances,
                                                     const Eigen::VectorXd& log_determinants);

// out(t, k) = log N(o_t; μ_k, σ²_k) for frames X [T, D]; out [T, K]. `kernel` must be supported.
void diagonal_log_densities(const DiagonalDensityWeights& weights, const Eigen::Ref<const Eigen::MatrixXd>& X,
                            Eigen::Ref<Eigen::MatrixXd> out, ProjectionKernel kernel);

// Component posteriors γ_t(k) of one sequence, frame by frame: frame t's pairs are
// (component[i], gamma[i]) for i in [row_start[t], row_start[t+1]), components ascending.
struct SparsePosteriors {
  std::vector<Eigen::Index> row_start;  // [T + 1], row_start[0] = 0
  std::vector<int> component;
  std::vector<double> gamma;
  void clear() {
    row_start.assign(1, 0);
    component.clear();
    gamma.clear();
  }
  Eigen::Index num_frames() const { return static_cast<Eigen::Index>(row_start.size()) - 1; }
};

// For frames t ascending and each pair (k, γ) of frame t with k in [k_begin, k_end):
//   sums.col(k) += γ [x_t; x_t ∘ x_t],  occupancy[k] += γ,  frames[k] += 1,
// x_t = X.col(t). X [D, T] (a frame per column, T = posteriors.num_frames()), sums [2D, K],
// occupancy and frames [K]. Each frame is read once for all of its components, and a
// component's sums are taken t ascending, so calls over blocks of components and over
// consecutive sequences give the same bits as one call over everything.
void accumulate_posterior_moments(const SparsePosteriors& posteriors, const Eigen::Ref<const Eigen::MatrixXd>& X,
                                  int k_begin, int k_end, Eigen::Ref<Eigen::MatrixXd> sums, double* occupancy,
                                  long* frames, ProjectionKernel kernel);

}  // namespace avhmm
