// The two dense loops of diagonal-covariance Baum-Welch, as kernels with a portable and an
// AVX2+FMA body chosen at run time (ProjectionKernel, gaussian_projection.h), because the
// default build's Eigen is compiled for SSE2 only and must stay so (one set of flags for
// every translation unit that instantiates Eigen's templates):
//
//   densities      log N(o_t; μ_k, σ²_k) = c_k + Σ_d (a_kd o_td² + b_kd o_td),
//                  a = −1/(2σ²), b = μ/σ², c_k = −½ (Σ_d μ²_kd/σ²_kd + log|Σ_k| + D log 2π):
//                  [o², o] [T, 2D] times [a; b] [2D, K], tiled 16 (AVX-512), 8 (AVX2) or 4
//                  frames × 4 components, d ascending (AVX-512: AVX2's bits).
//   accumulation   s_k += γ_t(k) m_t over the frames with γ_t(k) ≥ a threshold, m_t a frame's
//                  [x, x²] [2D]: the posteriors of a diagonal model are nearly hard, so most
//                  pairs are skipped (sparse, not a [K, T] × [T, 2D] product).
//
// Both bodies do the same operations in the same order; they differ only by FMA's single
// rounding (~1e-16 relative), and the portable body gives the same bits on every target.
// Inputs are finite (the callers check); no fast-math.
#pragma once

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

// sums.col(k) += γ(t) · moments.col(t) for every t with γ(t) ≥ threshold (and > 0), t
// ascending; returns Σ of those γ(t) and counts them into *frames. gamma [T], moments
// [2D, T] (a frame per column), sums: one column [2D].
double accumulate_posterior_moments(const Eigen::Ref<const Eigen::VectorXd>& gamma,
                                    const Eigen::Ref<const Eigen::MatrixXd>& moments, double threshold,
                                    Eigen::Ref<Eigen::VectorXd> sums, long* frames, ProjectionKernel kernel);

}  // namespace avhmm
