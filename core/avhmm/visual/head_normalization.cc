#include "avhmm/visual/head_normalization.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <string>

namespace avhmm {

const char* head_motion_name(HeadMotion motion) {
  switch (motion) {
    case HeadMotion::kNone: return "none";
    case HeadMotion::kTranslation: return "translation";
    case HeadMotion::kRigid: return "rigid";
    case HeadMotion::kSimilarity: return "similarity";
  }
  return "none";
}

Result<SimilarityTransform> align_points(const Eigen::Ref<const Eigen::MatrixXd>& source,
                                         const Eigen::Ref<const Eigen::MatrixXd>& target, HeadMotion motion) {
  const Eigen::Index count = source.rows(), dim = source.cols();
  if (target.rows() != count || target.cols() != dim || count < 1 || dim < 1) {
    return Status::Error("align_points: source " + std::to_string(count) + "x" + std::to_string(dim) + " and target " +
                         std::to_string(target.rows()) + "x" + std::to_string(target.cols()) +
                         ", expected the same non-empty shape");
  }
  if (!source.allFinite() || !target.allFinite()) return Status::Error("align_points: points are not finite");
  SimilarityTransform transform;
  transform.rotation = Eigen::MatrixXd::Identity(dim, dim);
  const Eigen::VectorXd source_mean = source.colwise().mean().transpose();
  const Eigen::VectorXd target_mean = target.colwise().mean().transpose();
  if (motion == HeadMotion::kNone) {
    transform.translation = Eigen::VectorXd::Zero(dim);
    return transform;
  }
  if (motion == HeadMotion::kTranslation) {
    transform.translation = target_mean - source_mean;
    return transform;
  }
  // Umeyama 1991: Σ = Ycᵀ Xc / n = U D Vᵀ, R = U S Vᵀ, c = tr(D S) / σ²_x, t = μ_y − c R μ_x.
  const Eigen::MatrixXd xc = source.rowwise() - source_mean.transpose();
  const Eigen::MatrixXd yc = target.rowwise() - target_mean.transpose();
  const double source_variance = xc.squaredNorm() / static_cast<double>(count);
  const Eigen::MatrixXd sigma = (yc.transpose() * xc) / static_cast<double>(count);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd singular = svd.singularValues();
  // A rotation is determined when Σ has rank ≥ dim − 1 (2 distinct points in 2-D, 3
  // non-collinear in 3-D).
  const double target_variance = yc.squaredNorm() / static_cast<double>(count);
  const double threshold = 1e-9 * std::sqrt(source_variance * target_variance);
  if (!(source_variance > 1e-20) || (dim >= 2 && !(singular(dim - 2) > threshold))) {
    return Status::Error("align_points: " + std::to_string(count) + " reference point(s) in " + std::to_string(dim) +
                         "-D do not determine a rotation (need " + (dim == 2 ? "2 distinct" : "3 non-collinear") +
                         " points)");
  }
  Eigen::VectorXd s = Eigen::VectorXd::Ones(dim);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(dim - 1) = -1;
  transform.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  if (motion == HeadMotion::kSimilarity) transform.scale = singular.dot(s) / source_variance;
  transform.translation = target_mean - transform.scale * transform.rotation * source_mean;
  return transform;
}

Eigen::MatrixXd reference_points(const HeadReference& reference, const Eigen::Ref<const Eigen::RowVectorXd>& face,
                                 int mark_dim) {
  const Eigen::Index marks = face.size() / mark_dim;
  Eigen::MatrixXd points(reference.marks.size(), mark_dim);
  for (size_t r = 0; r < reference.marks.size(); ++r)
    for (int axis = 0; axis < mark_dim; ++axis) points(r, axis) = face(axis * marks + reference.marks[r]);
  return points;
}

namespace {

Status check_marks(const std::vector<int>& marks, Eigen::Index face_size, int mark_dim, HeadMotion motion) {
  if (mark_dim != 2 && mark_dim != 3) return Status::Error("head reference: mark dimension " + std::to_string(mark_dim) + ", expected 2 or 3");
  if (face_size % mark_dim != 0) {
    return Status::Error("head reference: face vectors of " + std::to_string(face_size) +
                         " values are not a whole number of " + std::to_string(mark_dim) + "-D marks");
  }
  const Eigen::Index count = face_size / mark_dim;
  for (int m : marks) {
    if (m < 0 || m >= count) {
      return Status::Error("head reference: mark index " + std::to_string(m) + " is not in 0.." +
                           std::to_string(count - 1));
    }
  }
  const size_t needed = motion == HeadMotion::kNone ? 0 : motion == HeadMotion::kTranslation ? 1 : (mark_dim == 2 ? 2 : 3);
  if (marks.size() < needed) {
    return Status::Error("head reference: " + std::to_string(marks.size()) + " reference mark(s), this motion model needs " +
                         std::to_string(needed));
  }
  return Status::Ok();
}

}  // namespace

Result<HeadReference> make_head_reference(const Eigen::Ref<const Eigen::MatrixXd>& faces, int mark_dim,
                                          std::vector<int> marks, HeadMotion motion) {
  AVHMM_RETURN_IF_ERROR(check_marks(marks, faces.cols(), mark_dim, motion));
  HeadReference reference;
  reference.motion = motion;
  reference.marks = std::move(marks);
  reference.positions = Eigen::MatrixXd::Zero(reference.marks.size(), mark_dim);
  Eigen::Index used = 0;
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    if (!faces.row(t).allFinite()) continue;
    reference.positions += reference_points(reference, faces.row(t), mark_dim);
    ++used;
  }
  if (used == 0 && motion != HeadMotion::kNone) return Status::Error("head reference: no finite frame to take the reference from");
  if (used > 0) reference.positions /= static_cast<double>(used);
  return reference;
}

Result<Eigen::MatrixXd> normalize_head(const HeadReference& reference, int mark_dim,
                                       const Eigen::Ref<const Eigen::MatrixXd>& faces) {
  if (reference.motion == HeadMotion::kNone) return Eigen::MatrixXd(faces);
  AVHMM_RETURN_IF_ERROR(check_marks(reference.marks, faces.cols(), mark_dim, reference.motion));
  if (reference.positions.rows() != static_cast<Eigen::Index>(reference.marks.size()) ||
      reference.positions.cols() != mark_dim) {
    return Status::Error("normalize_head: reference positions are " + std::to_string(reference.positions.rows()) + "x" +
                         std::to_string(reference.positions.cols()) + ", expected " +
                         std::to_string(reference.marks.size()) + "x" + std::to_string(mark_dim));
  }
  const Eigen::Index marks = faces.cols() / mark_dim;
  Eigen::MatrixXd out(faces.rows(), faces.cols());
  Eigen::MatrixXd points(marks, mark_dim);
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    if (!faces.row(t).allFinite()) {
      out.row(t).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    auto transform = align_points(reference_points(reference, faces.row(t), mark_dim), reference.positions,
                                  reference.motion);
    if (!transform.ok()) return Status::Error("normalize_head: frame " + std::to_string(t) + ": " + transform.message());
    for (int axis = 0; axis < mark_dim; ++axis) points.col(axis) = faces.row(t).segment(axis * marks, marks).transpose();
    const Eigen::MatrixXd moved =
        ((transform->scale * points * transform->rotation.transpose()).rowwise() + transform->translation.transpose());
    for (int axis = 0; axis < mark_dim; ++axis) out.row(t).segment(axis * marks, marks) = moved.col(axis).transpose();
  }
  return out;
}

}  // namespace avhmm
