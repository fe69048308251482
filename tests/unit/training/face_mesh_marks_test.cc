// Face-mesh vertices → iBUG-68 marks (core/avhmm/training/face_mesh_marks.h, ibug68_layout.h)
// on hand-made vertices: each mark takes the x, y of its own vertex (vertex k at a position no
// other vertex has), frames whose vertices are NaN are missing rows, a frame with some vertices
// non-finite and a wrong width are refused naming the frame and vertex; the layout is the one
// the importers write; the neutral frames are those of the first and last frames with a face.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "avhmm/training/face_mesh_marks.h"
#include "avhmm/training/ibug68_layout.h"

namespace avhmm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Vertex k of frame f at (1000 + k + f, 2000 + k − f, −k).
Eigen::MatrixXd made_up_vertices(int frames) {
  Eigen::MatrixXd v(frames, 3 * kFaceMeshVertices);
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < kFaceMeshVertices; ++k) {
      v(f, 3 * k) = 1000 + k + f;
      v(f, 3 * k + 1) = 2000 + k - f;
      v(f, 3 * k + 2) = -k;
    }
  return v;
}

TEST(Ibug68Layout, MarksReferencesFeaturePointsAndNeutral) {
  const CorpusLayout layout = ibug68_layout(25);
  EXPECT_EQ(layout.frame_rate_hz, 25);
  EXPECT_EQ(layout.marks.num_marks(), kIbug68MarkCount);
  EXPECT_EQ(layout.marks.dim, 2);
  EXPECT_EQ(layout.units, "px");
  EXPECT_EQ(layout.head_motion, HeadMotion::kSimilarity);
  EXPECT_EQ(layout.neutral.method, NeutralMethod::kUtteranceFrames);
  EXPECT_EQ(layout.marks.names.front(), "lip_corner_right");
  EXPECT_EQ(layout.feature_points.at("upper_lip_inner_mid"), "2.2");
  EXPECT_EQ(layout.feature_points.count("nose_bridge"), 0u);
  EXPECT_EQ(layout.reference_marks,
            (std::vector<std::string>{"nose_bridge", "nose_ridge_upper", "nose_ridge_lower", "nose_tip", "nostril_right", "nostril_left"}));
  for (const std::string& r : layout.reference_marks) EXPECT_GE(layout.marks.find(r), 0) << r;
}

TEST(FaceMeshMarks, EachMarkTakesItsVertexAndFacelessFramesAreMissing) {
  Eigen::MatrixXd v = made_up_vertices(4);
  v.row(2).setConstant(kNaN);  // no face
  auto faces = face_mesh_to_marks(v);
  ASSERT_TRUE(faces.ok()) << faces.message();
  const CorpusLayout layout = ibug68_layout(25);
  ASSERT_EQ(faces->rows(), 4);
  ASSERT_EQ(faces->cols(), layout.marks.face_size());
  // The inner-lip midpoints are the mesh's 13 and 14 (feature points 2.2 and 2.3), the chin 152.
  EXPECT_EQ(face_mesh_vertex_for_ibug(62), 13);
  EXPECT_EQ(face_mesh_vertex_for_ibug(66), 14);
  EXPECT_EQ(face_mesh_vertex_for_ibug(8), 152);
  EXPECT_EQ(face_mesh_vertex_for_ibug(0), -1);  // the jaw line is not a mark
  std::set<int> vertices;
  for (int m = 0; m < kIbug68MarkCount; ++m) {
    const int vertex = face_mesh_vertex_for_ibug(kIbug68Marks[m].ibug_index);
    ASSERT_GE(vertex, 0) << kIbug68Marks[m].name;
    ASSERT_LT(vertex, kFaceMeshVertices);
    vertices.insert(vertex);
    for (int f : {0, 1, 3}) {
      EXPECT_EQ((*faces)(f, layout.marks.column(m, 0)), 1000 + vertex + f) << kIbug68Marks[m].name;
      EXPECT_EQ((*faces)(f, layout.marks.column(m, 1)), 2000 + vertex - f) << kIbug68Marks[m].name;
    }
  }
  EXPECT_EQ(vertices.size(), static_cast<size_t>(kIbug68MarkCount)) << "two marks share a vertex";
  EXPECT_TRUE(faces->row(2).array().isNaN().all());
  EXPECT_TRUE(faces->topRows(2).allFinite());
  // A NaN in a vertex no mark uses does not matter.
  Eigen::MatrixXd w = made_up_vertices(1);
  w(0, 3 * 100) = kNaN;
  ASSERT_TRUE(face_mesh_to_marks(w).ok());
}

TEST(FaceMeshMarks, RefusesPartlyNonFiniteFramesAndWrongWidths) {
  Eigen::MatrixXd v = made_up_vertices(3);
  v(1, 3 * 14 + 1) = kNaN;
  auto a = face_mesh_to_marks(v);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.message(), "face-mesh vertices: frame 1 has a face but vertex 14 is not finite");
  v = made_up_vertices(3);
  v(2, 3 * 152) = std::numeric_limits<double>::infinity();
  auto b = face_mesh_to_marks(v);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.message(), "face-mesh vertices: frame 2 has a face but vertex 152 is not finite");
  auto c = face_mesh_to_marks(Eigen::MatrixXd::Zero(2, 2 * kFaceMeshVertices));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.message(), "face-mesh vertices: 936 values per frame, expected 468·3 = 1404 (x, y, z of every vertex)");
}

TEST(FaceMeshMarks, NeutralFramesAreTheFirstAndLastWithAFace) {
  EXPECT_EQ(neutral_frames_with_face(10, {}, 3), (std::vector<int>{0, 1, 2, 7, 8, 9}));
  EXPECT_EQ(neutral_frames_with_face(10, {0, 1, 8}, 3), (std::vector<int>{2, 7, 9}));
  // No face in the first and last three: the first and last three with one.
  EXPECT_EQ(neutral_frames_with_face(12, {0, 1, 2, 9, 10, 11}, 3), (std::vector<int>{3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(neutral_frames_with_face(12, {0, 1, 2, 3, 4, 9, 10, 11}, 3), (std::vector<int>{5, 6, 7, 8}));
  EXPECT_EQ(neutral_frames_with_face(4, {}, 3), (std::vector<int>{0, 1, 2, 3}));  // short: every frame once
  Eigen::MatrixXd faces = Eigen::MatrixXd::Zero(10, 4);
  faces(0, 3) = kNaN;
  faces(8, 0) = kNaN;
  EXPECT_EQ(neutral_frames_with_face(faces, 3), (std::vector<int>{1, 2, 7, 9}));
}

}  // namespace
}  // namespace avhmm
