// Which corpus mark is which MPEG-4 feature point, and the neutral face the FAPs are
// measured from: everything needed to turn a frame of marks into FAP values and back.
// Stored in the model file (models/FORMAT.md) when the corpus carries lip feature points.
//
// Marks come as a face vector f = [x_1..x_P, y_1..y_P(, z_1..z_P)] (coordinate-major, as
// VisualBasis), in the corpus's own axes. An AxisMap says how they become the MPEG-4 face
// frame (+x = the face's own left, +y = up, +z = toward the viewer):
//   image()  x right, y down (pixels; the subject's left is on the image's right):
//            MPEG-4 (x, y) = (x, −y), no z
//   mpeg4()  already in the MPEG-4 frame (2-D or 3-D)
//   haskins_ema()  x anterior, y lateral (left +), z superior (mm): MPEG-4 (y, z, x)
// Feature points a corpus lacks are simply absent — never invented — and so are the FAPs
// that need them or an axis the corpus lacks (z for thrust_jaw and the push_*_lip FAPs).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_table.h"
#include "avhmm/fap/fapu.h"

namespace avhmm {

// MPEG-4 axis a (0 x, 1 y, 2 z) = sign[a] · corpus coordinate source[a]; source −1: absent.
struct AxisMap {
  std::array<int, 3> source = {0, 1, -1};
  std::array<int, 3> sign = {1, -1, 1};

  static AxisMap image() { return {{0, 1, -1}, {1, -1, 1}}; }
  static AxisMap mpeg4(int dim) { return {{0, 1, dim == 3 ? 2 : -1}, {1, 1, 1}}; }
  static AxisMap haskins_ema() { return {{1, 2, 0}, {1, 1, 1}}; }
  bool has(int axis) const { return source[axis] >= 0; }
};

// One mapped feature point: FP `feature_point` ("8.3") is corpus mark `mark_index`.
struct FeaturePointMark {
  std::string feature_point;
  std::string mark;
  int mark_index = -1;
};

struct FapMapping {
  std::vector<std::string> mark_names;     // the corpus's P marks, in face-vector order
  int dim = 2;                             // coordinates per mark (2 or 3)
  AxisMap axes;
  std::vector<FeaturePointMark> points;    // [F] mapped feature points
  Eigen::MatrixXd neutral;                 // [F, 3] FP positions on the neutral face, MPEG-4 frame; NaN: axis absent
  Fapu fapu;
  std::vector<int> faps;                   // ids of the FAPs these points define, increasing

  int num_marks() const { return static_cast<int>(mark_names.size()); }
  int face_size() const { return num_marks() * dim; }
  // Row of `feature_point` in `points` / `neutral`, or −1.
  int find_point(const std::string& feature_point) const;
};

// Builds a mapping from (feature point, mark name) pairs and the neutral face vector
// `neutral_face` [P·dim] (the visual basis's f_0, in corpus axes). Fails on an unknown
// mark name, an FP named twice, an FP id that is not of the form G.N (G 2..11, N 1..16),
// a non-finite neutral coordinate of a mapped mark, or FAPUs that cannot be measured.
Result<FapMapping> make_fap_mapping(const std::vector<std::string>& mark_names, int dim, const AxisMap& axes,
                                    const std::vector<std::pair<std::string, std::string>>& feature_points,
                                    const Eigen::Ref<const Eigen::VectorXd>& neutral_face,
                                    const FapuOptions& fapu_options = {});

// The feature point pairs for marks named as in docs/corpus.md ("lip_corner_left" → 8.3,
// "upper_lip_outer_mid" → 8.1, "chin" → 2.1, …) and the GRID mouth subset's names
// ("lcorner_L", "ulip_outer", …): every mark whose name is known; others are skipped.
std::vector<std::pair<std::string, std::string>> known_feature_points(const std::vector<std::string>& mark_names);

// The supported FAPs whose feature point is mapped and whose axis and FAPU are available:
// what make_fap_mapping stores in `faps`.
std::vector<int> faps_defined_by(const FapMapping& mapping);

// Checks a mapping read from a model file: shapes, mark indices in range, finite FAPUs
// where its FAPs need them, FAP list consistent with the points and axes.
Status validate_fap_mapping(const FapMapping& mapping);

}  // namespace avhmm
