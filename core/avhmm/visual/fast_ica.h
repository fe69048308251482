// FastICA with symmetric decorrelation (Hyvärinen 1999, "Fast and robust fixed-point
// algorithms for independent component analysis", the "parallel" algorithm of the FastICA
// package and of scikit-learn): whiten to unit variance, then iterate
//   W ← (W Wᵀ)^(-1/2) W',  W' = E[g(W z) zᵀ] − diag(E[g'(W z)]) W,  g = tanh(α·)  (logcosh)
// until max_i |1 − |w_i · w_i_old|| < tolerance.
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct FastIcaOptions {
  int max_iterations = 200;  // as scikit-learn
  double tolerance = 1e-4;   // as scikit-learn
  double alpha = 1.0;        // logcosh parameter, in [1, 2]
  // Seed of the initial unmixing matrix (standard normal entries from mt19937_64 through
  // avhmm's own Box-Muller, so native and wasm draw the same numbers).
  std::uint64_t seed = 0;
  // Optional explicit initial matrix [K, K] (e.g. scikit-learn's w_init); overrides seed.
  std::optional<Eigen::MatrixXd> initial_unmixing;
};

struct FastIca {
  Eigen::VectorXd mean;       // [D]
  Eigen::MatrixXd unmixing;   // [K, D]: sources s = unmixing · (x − mean), unit variance
  Eigen::MatrixXd mixing;     // [D, K]: x ≈ mean + mixing · s (pseudo-inverse of unmixing)
  int iterations = 0;
  bool converged = false;
  double final_change = 0;    // the last max_i |1 − |w_i · w_i_old||
};

// Separates the rows of `data` [T, D] into K = D independent components (reduce with PCA
// first). Fails on non-finite data, T ≤ D, a singular covariance or a bad initial matrix.
// Not converging is not a failure: see FastIca::converged.
Result<FastIca> fit_fast_ica(const Eigen::Ref<const Eigen::MatrixXd>& data, const FastIcaOptions& options = {});

// Sources [T, K] = (data − mean) · unmixingᵀ.
Eigen::MatrixXd fast_ica_transform(const FastIca& ica, const Eigen::Ref<const Eigen::MatrixXd>& data);

}  // namespace avhmm
