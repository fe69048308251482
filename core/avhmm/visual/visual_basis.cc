#include "avhmm/visual/visual_basis.h"

#include <Eigen/QR>
#include <algorithm>
#include <Eigen/SVD>
#include <limits>
#include <string>

#include "avhmm/visual/pca.h"

namespace avhmm {

int MarkLayout::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {

Status check_layout(const MarkLayout& marks, const char* who) {
  if (marks.dim != 2 && marks.dim != 3) {
    return Status::Error(std::string(who) + ": mark dimension " + std::to_string(marks.dim) + ", expected 2 or 3");
  }
  if (marks.names.empty()) return Status::Error(std::string(who) + ": no marks");
  return Status::Ok();
}

std::string shape(Eigen::Index rows, Eigen::Index cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

}  // namespace

Result<VisualBasis> build_visual_basis(MarkLayout marks, HeadReference head, Eigen::VectorXd neutral,
                                       const Eigen::Ref<const Eigen::MatrixXd>& deformations,
                                       const VisualBasisOptions& options, VisualBasisReport* report) {
  AVHMM_RETURN_IF_ERROR(check_layout(marks, "visual basis"));
  const Eigen::Index size = marks.face_size();
  if (deformations.cols() != size || neutral.size() != size) {
    return Status::Error("visual basis: deformations " + shape(deformations.rows(), deformations.cols()) +
                         " and neutral face of " + std::to_string(neutral.size()) + " values, expected " +
                         std::to_string(size) + " columns (" + std::to_string(marks.num_marks()) + " marks x " +
                         std::to_string(marks.dim) + ")");
  }
  if (!neutral.allFinite()) return Status::Error("visual basis: the neutral face has NaN values");
  if (options.num_components < 0 || options.num_components > size) {
    return Status::Error("visual basis: K = " + std::to_string(options.num_components) + " is not in 1.." +
                         std::to_string(size) + " (or 0 for a variance fraction)");
  }
  std::vector<Eigen::Index> finite;
  for (Eigen::Index t = 0; t < deformations.rows(); ++t)
    if (deformations.row(t).allFinite()) finite.push_back(t);
  const Eigen::Index needed = std::max(options.num_components, 1) + 2;
  if (static_cast<Eigen::Index>(finite.size()) < needed) {
    return Status::Error("visual basis: " + std::to_string(finite.size()) + " complete frames (of " +
                         std::to_string(deformations.rows()) + "), need at least " + std::to_string(needed));
  }
  Eigen::MatrixXd data(finite.size(), size);
  for (size_t i = 0; i < finite.size(); ++i) data.row(i) = deformations.row(finite[i]);

  PcaOptions pca_options;
  pca_options.num_components = options.num_components;
  pca_options.variance_fraction = options.variance_fraction;
  auto pca = fit_pca(data, pca_options);
  if (!pca.ok()) return Status::Error("visual basis: " + pca.message());
  auto ica = fit_fast_ica(pca_transform(*pca, data), options.ica);
  if (!ica.ok()) return Status::Error("visual basis: " + ica.message());

  // Deformation d ≈ pca.mean + componentsᵀ (ica.mean + mixing s); u_k = componentsᵀ mixing_k.
  Eigen::MatrixXd u = pca->components.transpose() * ica->mixing;  // [P·dim, K]
  const Eigen::Index k_count = u.cols();
  std::vector<Eigen::Index> order(k_count);
  for (Eigen::Index k = 0; k < k_count; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return u.col(a).norm() > u.col(b).norm(); });
  VisualBasis basis;
  basis.marks = std::move(marks);
  basis.head = std::move(head);
  basis.neutral = std::move(neutral);
  basis.components.resize(size, k_count);
  for (Eigen::Index k = 0; k < k_count; ++k) {
    Eigen::VectorXd column = u.col(order[k]);
    Eigen::Index largest;
    column.cwiseAbs().maxCoeff(&largest);
    basis.components.col(k) = column(largest) < 0 ? Eigen::VectorXd(-column) : column;
  }
  if (report) {
    report->frames_used = static_cast<int>(finite.size());
    report->frames_skipped = static_cast<int>(deformations.rows() - finite.size());
    report->explained_variance_ratio = pca->explained_variance / pca->total_variance;
    report->ica_iterations = ica->iterations;
    report->ica_converged = ica->converged;
    report->ica_final_change = ica->final_change;
  }
  return basis;
}

Status validate_visual_basis(const VisualBasis& basis) {
  AVHMM_RETURN_IF_ERROR(check_layout(basis.marks, "visual basis"));
  const Eigen::Index size = basis.marks.face_size();
  if (basis.neutral.size() != size || basis.components.rows() != size || basis.components.cols() < 1) {
    return Status::Error("visual basis: neutral face of " + std::to_string(basis.neutral.size()) + " values and U " +
                         shape(basis.components.rows(), basis.components.cols()) + ", expected " +
                         std::to_string(size) + " values and " + std::to_string(size) + "xK with K >= 1");
  }
  if (!basis.neutral.allFinite() || !basis.components.allFinite()) {
    return Status::Error("visual basis: the neutral face or U has NaN or infinite values");
  }
  if (basis.components.cols() > size) return Status::Error("visual basis: K exceeds the face dimension");
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(basis.components);
  const Eigen::VectorXd singular = svd.singularValues();
  if (!(singular(singular.size() - 1) > 1e-10 * singular(0))) {
    return Status::Error("visual basis: the components U are linearly dependent");
  }
  const HeadReference& head = basis.head;
  if (head.motion != HeadMotion::kNone) {
    if (head.positions.rows() != static_cast<Eigen::Index>(head.marks.size()) || head.positions.cols() != basis.marks.dim ||
        !head.positions.allFinite()) {
      return Status::Error("visual basis: head reference positions are " +
                           shape(head.positions.rows(), head.positions.cols()) + ", expected finite " +
                           shape(head.marks.size(), basis.marks.dim));
    }
    for (int m : head.marks)
      if (m < 0 || m >= basis.marks.num_marks()) {
        return Status::Error("visual basis: head reference mark " + std::to_string(m) + " is not one of the " +
                             std::to_string(basis.marks.num_marks()) + " marks");
      }
  }
  return Status::Ok();
}

Result<Eigen::MatrixXd> fit_coefficients(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& faces) {
  return fit_coefficients(basis, faces, basis.neutral);
}

Result<Eigen::MatrixXd> fit_coefficients(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                         const Eigen::Ref<const Eigen::VectorXd>& neutral) {
  const Eigen::Index size = basis.components.rows();
  if (faces.cols() != size || neutral.size() != size) {
    return Status::Error("fit_coefficients: faces " + shape(faces.rows(), faces.cols()) + " and neutral face of " +
                         std::to_string(neutral.size()) + " values, expected " + std::to_string(size) +
                         " columns as the basis");
  }
  if (!neutral.allFinite()) return Status::Error("fit_coefficients: the neutral face has NaN values");
  // Least squares through a QR of U (well conditioned for K ≪ P·dim; no normal equations).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(basis.components);
  if (qr.rank() < basis.components.cols()) return Status::Error("fit_coefficients: the basis components are dependent");
  Eigen::MatrixXd out(faces.rows(), basis.components.cols());
  const Eigen::MatrixXd rhs = (faces.rowwise() - neutral.transpose()).transpose();  // [P·dim, T]
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    if (!faces.row(t).allFinite()) {
      out.row(t).setConstant(std::numeric_limits<double>::quiet_NaN());
    } else {
      out.row(t) = qr.solve(rhs.col(t)).transpose();
    }
  }
  return out;
}

Eigen::MatrixXd reconstruct_faces(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& coefficients) {
  assert(coefficients.cols() == basis.components.cols());
  return (coefficients * basis.components.transpose()).rowwise() + basis.neutral.transpose();
}

Result<Eigen::VectorXd> neutral_face(const Eigen::Ref<const Eigen::MatrixXd>& faces, const std::vector<int>& frames) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(faces.cols());
  int used = 0;
  for (int f : frames) {
    if (f < 0 || f >= faces.rows()) {
      return Status::Error("neutral_face: frame " + std::to_string(f) + " is not in 0.." +
                           std::to_string(faces.rows() - 1));
    }
    if (!faces.row(f).allFinite()) continue;
    sum += faces.row(f).transpose();
    ++used;
  }
  if (used == 0) {
    return Status::Error("neutral_face: none of the " + std::to_string(frames.size()) +
                         " chosen frames is complete (all missing)");
  }
  return Eigen::VectorXd(sum / used);
}

}  // namespace avhmm
