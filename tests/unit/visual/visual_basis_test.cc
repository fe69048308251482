// VisualBasis properties: fit(reconstruct(o)) = o, head normalisation removes a rigid or
// similarity head motion exactly, building skips missing frames and reports ICA convergence.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "avhmm/common/random.h"
#include "avhmm/visual/head_normalization.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {
namespace {

// P = 5 marks in 2-D: two nose marks (still) and three mouth marks moved by two sources.
MarkLayout layout() { return MarkLayout{{"nose_bridge", "nose_tip", "lip_corner_right", "lip_corner_left", "lower_lip_outer_mid"}, 2}; }

Eigen::MatrixXd make_faces(int frames, std::uint64_t seed) {
  const MarkLayout marks = layout();
  Eigen::VectorXd rest(10);
  rest << 0, 0, -20, 20, 0,   // x
      -40, -10, 10, 10, 25;   // y
  Random random(seed);
  Eigen::MatrixXd faces(frames, 10);
  for (int t = 0; t < frames; ++t) {
    const double open = std::abs(std::sin(0.13 * t)) * 6, spread = random.uniform(-2, 2);
    Eigen::VectorXd f = rest;
    f(marks.column(2, 0)) -= spread;
    f(marks.column(3, 0)) += spread;
    f(marks.column(4, 1)) += open;
    f(marks.column(2, 1)) += 0.2 * open;
    f(marks.column(3, 1)) += 0.2 * open;
    for (int i = 4; i < 10; ++i) f(i) += 0.01 * random.normal();
    faces.row(t) = f.transpose();
  }
  return faces;
}

TEST(VisualBasis, FitOfReconstructionGivesTheCoefficientsBack) {
  const Eigen::MatrixXd faces = make_faces(300, 1);
  const Eigen::VectorXd neutral = faces.row(0).transpose();
  VisualBasisReport report;
  auto basis = build_visual_basis(layout(), {}, neutral, faces.rowwise() - neutral.transpose(), {}, &report);
  ASSERT_TRUE(basis.ok()) << basis.message();
  ASSERT_TRUE(validate_visual_basis(*basis).ok());
  EXPECT_EQ(basis->num_components(), 2);
  EXPECT_EQ(report.frames_used, 300);
  EXPECT_TRUE(report.ica_converged);
  EXPECT_GT(report.explained_variance_ratio.sum(), 0.99);
  Eigen::MatrixXd o(4, 2);
  o << 0, 0, 1.5, -0.5, -2, 3, 0.25, 0.75;
  const Eigen::MatrixXd back = reconstruct_faces(*basis, o);
  EXPECT_LT((back.row(0).transpose() - neutral).norm(), 1e-12);  // o = 0 is the neutral face
  auto fitted = fit_coefficients(*basis, back);
  ASSERT_TRUE(fitted.ok()) << fitted.message();
  EXPECT_LT((*fitted - o).cwiseAbs().maxCoeff(), 1e-10);
  // The training faces are reproduced up to the tracking noise.
  auto coeffs = fit_coefficients(*basis, faces);
  ASSERT_TRUE(coeffs.ok());
  EXPECT_LT((reconstruct_faces(*basis, *coeffs) - faces).cwiseAbs().maxCoeff(), 0.1);
}

TEST(VisualBasis, MissingFramesAreSkippedAndGiveNaN) {
  Eigen::MatrixXd faces = make_faces(200, 2);
  faces.row(7).setConstant(std::nan(""));
  faces(9, 3) = std::nan("");
  const Eigen::VectorXd neutral = faces.row(0).transpose();
  VisualBasisReport report;
  auto basis = build_visual_basis(layout(), {}, neutral, faces.rowwise() - neutral.transpose(), {}, &report);
  ASSERT_TRUE(basis.ok()) << basis.message();
  EXPECT_EQ(report.frames_used, 198);
  EXPECT_EQ(report.frames_skipped, 2);
  auto coeffs = fit_coefficients(*basis, faces);
  ASSERT_TRUE(coeffs.ok());
  EXPECT_TRUE(std::isnan((*coeffs)(7, 0)) && std::isnan((*coeffs)(9, 1)));
  EXPECT_TRUE(coeffs->row(8).allFinite());
}

TEST(VisualBasis, SameSeedIsDeterministic) {
  const Eigen::MatrixXd faces = make_faces(200, 3);
  const Eigen::VectorXd neutral = faces.row(0).transpose();
  auto a = build_visual_basis(layout(), {}, neutral, faces.rowwise() - neutral.transpose());
  auto b = build_visual_basis(layout(), {}, neutral, faces.rowwise() - neutral.transpose());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->components, b->components);
}

TEST(VisualBasis, RejectsShapesThatDisagree) {
  const Eigen::MatrixXd faces = make_faces(50, 4);
  auto bad = build_visual_basis(layout(), {}, Eigen::VectorXd::Zero(8), faces);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("expected 10 columns"), std::string::npos) << bad.message();
  VisualBasisOptions options;
  options.num_components = 2;
  auto few = build_visual_basis(layout(), {}, Eigen::VectorXd::Zero(10), faces.topRows(3), options);
  EXPECT_FALSE(few.ok());
  EXPECT_FALSE(neutral_face(faces, {0, 50}).ok());
}

TEST(VisualBasis, NeutralFaceIsTheMeanOfTheFiniteChosenFrames) {
  Eigen::MatrixXd faces = make_faces(10, 5);
  faces.row(1).setConstant(std::nan(""));
  auto n = neutral_face(faces, {0, 1, 2});
  ASSERT_TRUE(n.ok());
  EXPECT_LT((*n - 0.5 * (faces.row(0) + faces.row(2)).transpose()).norm(), 1e-12);
  EXPECT_FALSE(neutral_face(faces, {1}).ok());
}

// A known similarity head motion per frame: scale, rotation angle, shift.
Eigen::MatrixXd move_heads(const Eigen::MatrixXd& faces, int dim, bool with_scale, std::uint64_t seed) {
  Random random(seed);
  const Eigen::Index marks = faces.cols() / dim;
  Eigen::MatrixXd out(faces.rows(), faces.cols());
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    const double scale = with_scale ? random.uniform(0.8, 1.25) : 1.0;
    Eigen::MatrixXd rotation;
    if (dim == 2) {
      rotation = Eigen::Rotation2Dd(random.uniform(-0.3, 0.3)).toRotationMatrix();
    } else {
      rotation = Eigen::AngleAxisd(random.uniform(-0.3, 0.3),
                                   Eigen::Vector3d(random.normal(), random.normal(), random.normal()).normalized())
                     .toRotationMatrix();
    }
    Eigen::VectorXd shift(dim);
    for (int a = 0; a < dim; ++a) shift(a) = random.uniform(-30, 30);
    for (Eigen::Index m = 0; m < marks; ++m) {
      Eigen::VectorXd p(dim);
      for (int a = 0; a < dim; ++a) p(a) = faces(t, a * marks + m);
      const Eigen::VectorXd q = scale * rotation * p + shift;
      for (int a = 0; a < dim; ++a) out(t, a * marks + m) = q(a);
    }
  }
  return out;
}

TEST(HeadNormalization, RemovesASyntheticSimilarityMotionExactly2D) {
  // The reference marks stay still in the clean faces, so normalising the moved faces to
  // positions taken from the clean ones gives the clean faces back.
  Eigen::MatrixXd clean = make_faces(40, 6);
  for (int t = 0; t < 40; ++t) clean(t, 0) = 0, clean(t, 1) = 0, clean(t, 5) = -40, clean(t, 6) = -10;
  auto reference = make_head_reference(clean, 2, {0, 1}, HeadMotion::kSimilarity);
  ASSERT_TRUE(reference.ok()) << reference.message();
  auto back = normalize_head(*reference, 2, move_heads(clean, 2, true, 9));
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_LT((*back - clean).cwiseAbs().maxCoeff(), 1e-9);
  // Rigid motion needs no scale; the rigid model removes it too.
  reference->motion = HeadMotion::kRigid;
  auto rigid = normalize_head(*reference, 2, move_heads(clean, 2, false, 10));
  ASSERT_TRUE(rigid.ok());
  EXPECT_LT((*rigid - clean).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(HeadNormalization, RemovesARigidMotionExactly3D) {
  // 4 marks in 3-D; marks 0..2 are the still reference, mark 3 moves.
  Eigen::MatrixXd clean(20, 12);
  for (int t = 0; t < 20; ++t) {
    clean.row(t) << 0, 10, -10, 0.1 * t,   // x
        30, 0, 0, -20,                      // y
        5, -3, -3, 2 + std::sin(0.5 * t);   // z
  }
  auto reference = make_head_reference(clean, 3, {0, 1, 2}, HeadMotion::kRigid);
  ASSERT_TRUE(reference.ok()) << reference.message();
  auto back = normalize_head(*reference, 3, move_heads(clean, 3, false, 12));
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_LT((*back - clean).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(HeadNormalization, MissingFramesStayMissingAndDegenerateReferencesFail) {
  Eigen::MatrixXd faces = make_faces(5, 7);
  faces.row(2).setConstant(std::nan(""));
  auto reference = make_head_reference(faces, 2, {0, 1}, HeadMotion::kTranslation);
  ASSERT_TRUE(reference.ok());
  auto out = normalize_head(*reference, 2, faces);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->row(2).hasNaN());
  EXPECT_FALSE(make_head_reference(faces, 2, {0}, HeadMotion::kRigid).ok());
  EXPECT_FALSE(make_head_reference(faces, 2, {0, 9}, HeadMotion::kRigid).ok());
  Eigen::MatrixXd same(2, 2);
  same << 1, 2, 1, 2;  // two coincident points (rows)
  EXPECT_FALSE(align_points(same, same, HeadMotion::kRigid).ok());
}

}  // namespace
}  // namespace avhmm
