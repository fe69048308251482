// Principal component analysis of data rows [T, D]: the first step of the visual features
// (reduce the mark deformations before FastICA). Eigen-decomposition of the ML covariance;
// deterministic signs (each component's largest-magnitude entry is positive).
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct PcaOptions {
  // Number of components K; 0 means "choose by variance_fraction".
  int num_components = 0;
  // With num_components == 0: the smallest K whose components explain at least this
  // fraction of the total variance (1.0 keeps every component with non-zero variance).
  double variance_fraction = 1.0;
  // Components with an eigenvalue below relative_floor · largest eigenvalue are never
  // kept: they are numerical noise and would blow up the whitening that follows.
  double relative_floor = 1e-12;
};

struct Pca {
  Eigen::VectorXd mean;                // [D]
  Eigen::MatrixXd components;          // [K, D], orthonormal rows, by decreasing variance
  Eigen::VectorXd explained_variance;  // [K], eigenvalues of the ML covariance (divisor T)
  double total_variance = 0;           // trace of the covariance
  int num_components() const { return static_cast<int>(components.rows()); }
};

// Fits on the rows of `data` [T, D] (all finite, T ≥ 2). Fails on too few rows, non-finite
// values, a K larger than D or than the non-degenerate directions, or zero variance.
Result<Pca> fit_pca(const Eigen::Ref<const Eigen::MatrixXd>& data, const PcaOptions& options = {});

// Scores [T, K] = (data − mean) · componentsᵀ.
Eigen::MatrixXd pca_transform(const Pca& pca, const Eigen::Ref<const Eigen::MatrixXd>& data);
// Rows [T, D] = mean + scores · components.
Eigen::MatrixXd pca_inverse_transform(const Pca& pca, const Eigen::Ref<const Eigen::MatrixXd>& scores);

}  // namespace avhmm
