#include "avhmm/visual/pca.h"

#include <Eigen/Eigenvalues>
#include <string>

namespace avhmm {

Result<Pca> fit_pca(const Eigen::Ref<const Eigen::MatrixXd>& data, const PcaOptions& options) {
  const Eigen::Index rows = data.rows(), dim = data.cols();
  if (rows < 2 || dim < 1) {
    return Status::Error("pca: " + std::to_string(rows) + "x" + std::to_string(dim) +
                         " data, expected at least 2 rows and 1 column");
  }
  if (!data.allFinite()) return Status::Error("pca: data has NaN or infinite values; drop missing frames first");
  if (options.num_components < 0 || options.num_components > dim) {
    return Status::Error("pca: num_components " + std::to_string(options.num_components) + " is not in 0.." +
                         std::to_string(dim));
  }
  if (options.num_components == 0 && !(options.variance_fraction > 0 && options.variance_fraction <= 1)) {
    return Status::Error("pca: variance_fraction " + std::to_string(options.variance_fraction) +
                         " is not in (0, 1]");
  }
  Pca pca;
  pca.mean = data.colwise().mean().transpose();
  const Eigen::MatrixXd centered = data.rowwise() - pca.mean.transpose();
  const Eigen::MatrixXd covariance = (centered.transpose() * centered) / static_cast<double>(rows);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  if (eigen.info() != Eigen::Success) return Status::Error("pca: eigen-decomposition of the covariance failed");
  // Eigen sorts ascending; take from the end.
  const Eigen::VectorXd values = eigen.eigenvalues().reverse().cwiseMax(0.0);
  pca.total_variance = values.sum();
  if (!(pca.total_variance > 0)) return Status::Error("pca: the data have zero variance");
  Eigen::Index usable = 0;
  while (usable < dim && values(usable) > options.relative_floor * values(0)) ++usable;
  Eigen::Index keep = options.num_components;
  if (keep == 0) {
    double sum = 0;
    while (keep < usable && sum < options.variance_fraction * pca.total_variance * (1 - 1e-12)) sum += values(keep++);
  }
  if (keep > usable) {
    return Status::Error("pca: " + std::to_string(keep) + " components requested but the data span only " +
                         std::to_string(usable) + " non-degenerate directions");
  }
  pca.components.resize(keep, dim);
  pca.explained_variance = values.head(keep);
  for (Eigen::Index k = 0; k < keep; ++k) {
    Eigen::VectorXd v = eigen.eigenvectors().col(dim - 1 - k);
    Eigen::Index largest;
    v.cwiseAbs().maxCoeff(&largest);
    if (v(largest) < 0) v = -v;
    pca.components.row(k) = v.transpose();
  }
  return pca;
}

Eigen::MatrixXd pca_transform(const Pca& pca, const Eigen::Ref<const Eigen::MatrixXd>& data) {
  assert(data.cols() == pca.mean.size());
  return (data.rowwise() - pca.mean.transpose()) * pca.components.transpose();
}

Eigen::MatrixXd pca_inverse_transform(const Pca& pca, const Eigen::Ref<const Eigen::MatrixXd>& scores) {
  assert(scores.cols() == pca.num_components());
  return (scores * pca.components).rowwise() + pca.mean.transpose();
}

}  // namespace avhmm
