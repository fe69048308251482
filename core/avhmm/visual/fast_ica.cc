#include "avhmm/visual/fast_ica.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

// W ← (W Wᵀ)^(-1/2) W: the symmetric decorrelation that keeps the rows orthonormal
// without favouring any of them (unlike Gram-Schmidt deflation).
bool symmetric_decorrelation(Eigen::MatrixXd& w) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(w * w.transpose());
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd values = eigen.eigenvalues();
  if (!(values.minCoeff() > 1e-300)) return false;
  const Eigen::MatrixXd& u = eigen.eigenvectors();
  w = u * values.cwiseSqrt().cwiseInverse().asDiagonal() * u.transpose() * w;
  return true;
}

}  // namespace

Result<FastIca> fit_fast_ica(const Eigen::Ref<const Eigen::MatrixXd>& data, const FastIcaOptions& options) {
  const Eigen::Index rows = data.rows(), dim = data.cols();
  if (dim < 1 || rows <= dim) {
    return Status::Error("fast_ica: " + std::to_string(rows) + "x" + std::to_string(dim) +
                         " data, expected more rows (frames) than columns");
  }
  if (!data.allFinite()) return Status::Error("fast_ica: data has NaN or infinite values");
  if (options.max_iterations < 1 || !(options.tolerance > 0) || !(options.alpha >= 1 && options.alpha <= 2)) {
    return Status::Error("fast_ica: max_iterations " + std::to_string(options.max_iterations) + ", tolerance " +
                         std::to_string(options.tolerance) + ", alpha " + std::to_string(options.alpha) +
                         ": expected ≥ 1, > 0 and in [1, 2]");
  }
  FastIca ica;
  ica.mean = data.colwise().mean().transpose();
  const Eigen::MatrixXd centered = data.rowwise() - ica.mean.transpose();

  // Whitening z = Λ^(-1/2) Eᵀ (x − mean), eigenvectors by decreasing eigenvalue with a
  // positive first entry (the convention of scikit-learn's SVD whitening) — the first entry
  // that is not rounding noise: on PCA scores the covariance is diagonal up to rounding, a
  // first entry of ±1e-17 would flip the sign, and with it the basin a seeded start reaches,
  // from one machine's libm to another's.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen((centered.transpose() * centered) / static_cast<double>(rows));
  if (eigen.info() != Eigen::Success) return Status::Error("fast_ica: eigen-decomposition of the covariance failed");
  const Eigen::VectorXd values = eigen.eigenvalues().reverse();
  if (!(values(dim - 1) > 1e-12 * values(0))) {
    return Status::Error("fast_ica: the covariance is singular (eigenvalues " + std::to_string(values(0)) + " .. " +
                         std::to_string(values(dim - 1)) + "); reduce the data with PCA first");
  }
  Eigen::MatrixXd vectors = eigen.eigenvectors().rowwise().reverse();
  for (Eigen::Index k = 0; k < dim; ++k) {
    const double largest = vectors.col(k).cwiseAbs().maxCoeff();
    Eigen::Index first = 0;
    while (std::abs(vectors(first, k)) <= 1e-8 * largest) ++first;
    if (vectors(first, k) < 0) vectors.col(k) = -vectors.col(k);
  }
  const Eigen::MatrixXd whitening = values.cwiseSqrt().cwiseInverse().asDiagonal() * vectors.transpose();  // [K, D]
  const Eigen::MatrixXd z = whitening * centered.transpose();                                               // [K, T]

  Eigen::MatrixXd w;
  if (options.initial_unmixing) {
    w = *options.initial_unmixing;
    if (w.rows() != dim || w.cols() != dim || !w.allFinite()) {
      return Status::Error("fast_ica: initial_unmixing is " + std::to_string(w.rows()) + "x" +
                           std::to_string(w.cols()) + ", expected a finite " + std::to_string(dim) + "x" +
                           std::to_string(dim) + " matrix");
    }
  } else {
    Random random(options.seed);
    w.resize(dim, dim);
    for (Eigen::Index i = 0; i < dim; ++i)
      for (Eigen::Index j = 0; j < dim; ++j) w(i, j) = random.normal();
  }
  if (!symmetric_decorrelation(w)) return Status::Error("fast_ica: the initial unmixing matrix is singular");

  const double inverse_rows = 1.0 / static_cast<double>(rows);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    const Eigen::MatrixXd g = (options.alpha * (w * z)).array().tanh().matrix();  // [K, T]
    const Eigen::VectorXd g_prime_mean =
        (options.alpha * (1.0 - g.array().square())).matrix().rowwise().mean();      // [K]
    Eigen::MatrixXd next = (g * z.transpose()) * inverse_rows - g_prime_mean.asDiagonal() * w;
    if (!symmetric_decorrelation(next)) {
      return Status::Error("fast_ica: the update became singular at iteration " + std::to_string(iteration));
    }
    ica.final_change = ((next.cwiseProduct(w).rowwise().sum().cwiseAbs().array() - 1.0).abs()).maxCoeff();
    w = next;
    ica.iterations = iteration;
    if (ica.final_change < options.tolerance) {
      ica.converged = true;
      break;
    }
  }
  ica.unmixing = w * whitening;
  // W is orthogonal, so the pseudo-inverse of W·whitening is E Λ^(1/2) Wᵀ.
  ica.mixing = vectors * values.cwiseSqrt().asDiagonal() * w.transpose();
  return ica;
}

Eigen::MatrixXd fast_ica_transform(const FastIca& ica, const Eigen::Ref<const Eigen::MatrixXd>& data) {
  assert(data.cols() == ica.mean.size());
  return (data.rowwise() - ica.mean.transpose()) * ica.unmixing.transpose();
}

}  // namespace avhmm
