// Visual dynamics and maximum-likelihood parameter generation (MLPG; Tokuda et al. 2000):
// an AV-HMM whose visual block is [o_vt; Δo_vt] (or [o_vt; Δo_vt; ΔΔo_vt]) is inverted by
// estimating the whole track V = [v_0 … v_{W−1}] (each v_t [K]) under the static–dynamic
// constraint o_t = W_t V, with the windows
//   Δv_t = ½ (v_{t+1} − v_{t−1}),   ΔΔv_t = v_{t+1} − 2 v_t + v_{t−1},
// and v_{−1} = v_0, v_W = v_{W−1} at the ends (training computes its Δ the same way).
//
// The M-step of EM given the posteriors γ_t(j,m) maximises
//   Σ_t Σ_jm γ_t(j,m) log N(W_t V; E[o_v | o_at, j, m], Σ^v|a_jm),
// whose normal equations, with P_t = Σ_jm γ Φ^v_jm [D, D] and b_t = Σ_jm γ Φ^v_jm E[o_v|o_at,j,m]
// [D] (D = (1 + order)·K), are
//   (Σ_t W_tᵀ P_t W_t) V = Σ_t W_tᵀ b_t.
// The matrix is symmetric positive definite (W_t's static rows select v_t) and banded: a
// frame couples to the frames up to 2 away, so with V ordered frame by frame its scalar
// half-bandwidth is 3K − 1 (K − 1 without deltas, where the solve is eq. 7 frame by frame).
// It is solved by banded Cholesky, O(W·K·(3K)²). A frame whose deltas are unknown (the
// newest of a streaming window) enters with P_t's delta rows and columns 0.
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

inline constexpr int kMaxVisualDeltas = 2;

// track [K, W] (one frame per column) → observations [(1 + order)·K, W], frame t
// [v_t; Δv_t; ΔΔv_t] up to `order`. A non-finite frame makes its neighbours' deltas
// non-finite, so training cuts them with it.
void append_visual_deltas(const Eigen::Ref<const Eigen::MatrixXd>& track, int order,
                          Eigen::Ref<Eigen::MatrixXd> observations);

// Solves A x = b in place for a symmetric positive definite band matrix given by its lower
// band: band(d, i) = A(i + d, i) for d in [0, p], i + d < n ([p + 1, n]); band is
// overwritten by its Cholesky factor, rhs by x. Fails, naming the row, when a pivot is not
// positive (relative to the row's diagonal), i.e. A is singular or indefinite; failed_row,
// when given, receives that row.
Status banded_cholesky_solve(Eigen::Ref<Eigen::MatrixXd> band, Eigen::Ref<Eigen::VectorXd> rhs,
                             Eigen::Index* failed_row = nullptr);

// Scratch of solve_trajectory, reused across calls.
struct TrajectoryScratch {
  Eigen::MatrixXd band;   // [3K, W·K]
  Eigen::VectorXd rhs;    // [W·K]
};

// The MLPG solve above: precisions P_t side by side [D, D·W], weighted_means b_t [D, W],
// track [K, W] receives V. Fails, naming the frame, when the system is singular.
Status solve_trajectory(const Eigen::Ref<const Eigen::MatrixXd>& precisions,
                        const Eigen::Ref<const Eigen::MatrixXd>& weighted_means, int order,
                        Eigen::Ref<Eigen::MatrixXd> track, TrajectoryScratch& scratch);

}  // namespace avhmm
