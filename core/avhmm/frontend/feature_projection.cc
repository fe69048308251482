#include "avhmm/frontend/feature_projection.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

namespace avhmm {

Result<FeatureProjection> estimate_pca_projection(const std::vector<Eigen::MatrixXd>& sequences, int dims) {
  Eigen::Index D = -1, n = 0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const Eigen::MatrixXd& s = sequences[i];
    if (s.rows() == 0) continue;
    if (D < 0) D = s.cols();
    if (s.cols() != D)
      return Status::Error("projection: sequence " + std::to_string(i) + " has " + std::to_string(s.cols()) +
                           " columns, expected " + std::to_string(D));
    if (!s.allFinite()) return Status::Error("projection: sequence " + std::to_string(i) + " contains NaN or Inf");
    n += s.rows();
  }
  if (n < 2) return Status::Error("projection: fewer than 2 frames to estimate it from");
  if (dims < 1 || dims > D)
    return Status::Error("projection: " + std::to_string(dims) + " dimensions asked of " + std::to_string(D) +
                         "-dimensional frames, expected 1 .. " + std::to_string(D));
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(D);
  for (const Eigen::MatrixXd& s : sequences)
    if (s.rows() > 0) mean += s.colwise().sum().transpose();
  mean /= static_cast<double>(n);
  Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(D, D);
  for (const Eigen::MatrixXd& s : sequences) {
    if (s.rows() == 0) continue;
    const Eigen::MatrixXd centred = s.rowwise() - mean.transpose();
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(centred.transpose());
  }
  scatter = scatter.selfadjointView<Eigen::Lower>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scatter / static_cast<double>(n));
  if (eigen.info() != Eigen::Success) return Status::Error("projection: the eigen-decomposition did not converge");
  FeatureProjection out;
  out.mean = std::move(mean);
  out.matrix.resize(dims, D);
  for (int k = 0; k < dims; ++k) {
    Eigen::VectorXd axis = eigen.eigenvectors().col(D - 1 - k);  // eigenvalues ascend
    Eigen::Index largest;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis(largest) < 0) axis = -axis;
    out.matrix.row(k) = axis.transpose();
  }
  return out;
}

Status validate(const FeatureProjection& projection) {
  if (projection.matrix.rows() < 1 || projection.matrix.cols() < 1 || projection.mean.size() != projection.matrix.cols())
    return Status::Error("projection: matrix is " + std::to_string(projection.matrix.rows()) + "x" +
                         std::to_string(projection.matrix.cols()) + " and mean has " +
                         std::to_string(projection.mean.size()) + " entries, expected [Dp, Da] and [Da], Dp >= 1");
  if (!projection.matrix.allFinite() || !projection.mean.allFinite())
    return Status::Error("projection: contains NaN or Inf");
  return Status::Ok();
}

Result<Eigen::MatrixXd> apply_projection(const FeatureProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  if (x.cols() != projection.input_dim())
    return Status::Error("projection: frames have " + std::to_string(x.cols()) + " dimensions, expected " +
                         std::to_string(projection.input_dim()));
  Eigen::MatrixXd out(x.rows(), projection.output_dim());
  Eigen::VectorXd scratch(projection.input_dim()), frame(projection.output_dim());
  for (Eigen::Index t = 0; t < x.rows(); ++t) {
    project_frame(projection, x.row(t).transpose(), scratch, frame);
    out.row(t) = frame.transpose();
  }
  return out;
}

void project_frame(const FeatureProjection& projection, const Eigen::Ref<const Eigen::VectorXd>& x,
                   Eigen::VectorXd& scratch, Eigen::Ref<Eigen::VectorXd> out) {
  scratch = x - projection.mean;
  out.noalias() = projection.matrix * scratch;
}

}  // namespace avhmm
