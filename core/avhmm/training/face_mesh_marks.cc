#include "avhmm/training/face_mesh_marks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "avhmm/training/ibug68_layout.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

namespace {

// iBUG-300W point → MediaPipe mesh vertex. Lips and chin: the vertices web/face/feature_points.json
// gives their MPEG-4 feature points (8.x outer and 2.x inner lip contour, 2.1 chin), the points
// between them on the same contours (FACEMESH_LIPS); nose: the vertex nearest to face-api's point
// on GRID s1 (mean over 7 clips, 0.9-2.9 px), 2 being 9.15 (subnasale).
constexpr std::pair<int, int> kIbugToMesh[] = {
    {48, 61},  {49, 39},  {50, 37},  {51, 0},   {52, 267}, {53, 269}, {54, 291}, {55, 405},
    {56, 314}, {57, 17},  {58, 84},  {59, 181}, {60, 78},  {61, 81},  {62, 13},  {63, 311},
    {64, 308}, {65, 402}, {66, 14},  {67, 178}, {8, 152},  {27, 6},   {28, 197}, {29, 5},
    {30, 4},   {31, 75},  {32, 20},  {33, 2},   {34, 250}, {35, 290},
};

}  // namespace

int face_mesh_vertex_for_ibug(int ibug_index) {
  for (const auto& [ibug, vertex] : kIbugToMesh)
    if (ibug == ibug_index) return vertex;
  return -1;
}

namespace {

// The mapping over any row-major or Eigen source: vertex(f, c) is value c of frame f.
template <class Vertex>
Result<Eigen::MatrixXd> marks_of(Eigen::Index frames, const Vertex& vertex) {
  MarkLayout marks;
  marks.dim = 2;
  int vertex_of[kIbug68MarkCount];
  for (int m = 0; m < kIbug68MarkCount; ++m) {
    marks.names.push_back(kIbug68Marks[m].name);
    vertex_of[m] = face_mesh_vertex_for_ibug(kIbug68Marks[m].ibug_index);
  }
  Eigen::MatrixXd faces = Eigen::MatrixXd::Constant(frames, marks.face_size(), std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index f = 0; f < frames; ++f) {
    int nan = 0, bad = -1;
    for (int m = 0; m < kIbug68MarkCount; ++m) {
      const double x = vertex(f, 3 * vertex_of[m]), y = vertex(f, 3 * vertex_of[m] + 1);
      nan += std::isnan(x) + std::isnan(y);
      if (bad < 0 && !(std::isfinite(x) && std::isfinite(y))) bad = vertex_of[m];
    }
    if (nan == 2 * kIbug68MarkCount) continue;  // no face in this frame
    if (bad >= 0)
      return Status::Error("face-mesh vertices: frame " + std::to_string(f) + " has a face but vertex " +
                           std::to_string(bad) + " is not finite");
    for (int m = 0; m < kIbug68MarkCount; ++m) {
      faces(f, marks.column(m, 0)) = vertex(f, 3 * vertex_of[m]);
      faces(f, marks.column(m, 1)) = vertex(f, 3 * vertex_of[m] + 1);
    }
  }
  return faces;
}

}  // namespace

Result<Eigen::MatrixXd> face_mesh_to_marks(const Eigen::Ref<const Eigen::MatrixXd>& vertices) {
  if (vertices.cols() != 3 * kFaceMeshVertices)
    return Status::Error("face-mesh vertices: " + std::to_string(vertices.cols()) + " values per frame, expected 468·3 = " +
                         std::to_string(3 * kFaceMeshVertices) + " (x, y, z of every vertex)");
  return marks_of(vertices.rows(), [&](Eigen::Index f, int c) { return vertices(f, c); });
}

Result<Eigen::MatrixXd> face_mesh_to_marks(const float* vertices, Eigen::Index frames) {
  constexpr Eigen::Index kWidth = 3 * kFaceMeshVertices;
  return marks_of(frames, [&](Eigen::Index f, int c) { return static_cast<double>(vertices[f * kWidth + c]); });
}

std::vector<int> neutral_frames_with_face(int frames, const std::vector<int>& missing, int count) {
  auto has_face = [&](int f) { return !std::binary_search(missing.begin(), missing.end(), f); };
  std::vector<int> out;
  for (int f = 0; f < frames; ++f)
    if ((f < count || f >= frames - count) && has_face(f)) out.push_back(f);
  if (!out.empty()) return out;
  std::vector<int> tracked;
  for (int f = 0; f < frames; ++f)
    if (has_face(f)) tracked.push_back(f);
  const size_t n = std::min(tracked.size(), static_cast<size_t>(2 * std::max(count, 0)));
  out.assign(tracked.begin(), tracked.begin() + n / 2);
  out.insert(out.end(), tracked.end() - (n - n / 2), tracked.end());
  return out;
}

std::vector<int> neutral_frames_with_face(const Eigen::Ref<const Eigen::MatrixXd>& faces, int count) {
  std::vector<int> missing;
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    if (faces.row(f).hasNaN()) missing.push_back(static_cast<int>(f));
  return neutral_frames_with_face(static_cast<int>(faces.rows()), missing, count);
}

}  // namespace avhmm
