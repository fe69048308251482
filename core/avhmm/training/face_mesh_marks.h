// MediaPipe face-mesh vertices → the iBUG-68 corpus marks (ibug68_layout.h): one mapping for
// `avhmm corpus import video --landmarks mesh` (which reads the vertices from the CSVs of
// tools/track/mesh_landmarks.mjs) and for a page that tracks the webcam itself, so that both
// give the same marks from the same vertices.
//
// Shapes: vertices [T, 468·3], one frame per row, (x_0, y_0, z_0, …, x_467, y_467, z_467)
// in pixels of the video frame, y down (z is not used); faces [T, P·2] with P = 30, in the
// layout's coordinate-major order (x_1..x_P, y_1..y_P): face(t, m) = vertex v(m) of frame t,
// v(m) = face_mesh_vertex_for_ibug(kIbug68Marks[m].ibug_index).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

constexpr int kFaceMeshVertices = 468;

// The mesh vertex (0..467) that stands for iBUG-300W point `ibug_index` (the points of
// kIbug68Marks: 8, 27-35, 48-67), or -1. Lip contours and the chin are the vertices of
// web/face/feature_points.json where it has the feature point.
int face_mesh_vertex_for_ibug(int ibug_index);

// The marks of every frame. A frame whose mark vertices are all NaN has no face (the
// tracker found none): its row of faces is NaN (a missing frame). Fails naming the frame
// and vertex when only some of them are non-finite, or when `vertices` is not 468·3 wide.
Result<Eigen::MatrixXd> face_mesh_to_marks(const Eigen::Ref<const Eigen::MatrixXd>& vertices);
// The same for `frames` rows of float vertices, row-major [frames · 468·3], as a page and a
// saved session hold them (a take's vertices in double would take twice the memory).
Result<Eigen::MatrixXd> face_mesh_to_marks(const float* vertices, Eigen::Index frames);

// The neutral frames of an utterance of `frames` frames with no face in `missing` (sorted):
// those of the first and last `count` frames that have a face; when none of them has one,
// the first and last `count` frames with a face (a take that begins before the speaker is
// in the picture). Not simply the first frames with a face: after a broken start the
// speaker may be talking already (GRID lgbf8n: frames 12-14 are speech, its last frames are
// rest). For the layout's NeutralMethod::kUtteranceFrames.
std::vector<int> neutral_frames_with_face(int frames, const std::vector<int>& missing, int count);
// The same for faces [T, P·dim] whose rows with a NaN are the frames without a face.
std::vector<int> neutral_frames_with_face(const Eigen::Ref<const Eigen::MatrixXd>& faces, int count);

}  // namespace avhmm
