// The lip opening of a face track: the distance between an upper-lip and a lower-lip
// midpoint mark, per frame. It is what a viewer reads first off a talking mouth and the one
// mouth measure every corpus has (GRID's inner-lip landmarks, the EMA lip sensors), so it
// scores a model across mark sets, speakers and corpora (`avhmm eval --opening`).
//
//   opening_t = ‖ f_t[upper] − f_t[lower] ‖   over all coordinates of the two marks
//
// Both marks lie on the midline, so the distance is the midsagittal one (vertical, plus
// depth for 3-D marks); the lateral term is their small fixed misplacement. Units are the
// corpus's; the scores that use it (Pearson r) are scale-free.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

struct LipOpeningMarks {
  int upper = -1;     // mark index of the upper-lip midpoint
  int lower = -1;     // mark index of the lower-lip midpoint
  bool inner = true;  // inner-lip midpoints (MPEG-4 FPs 2.2, 2.3); false: outer (8.1, 8.2)
};

// The inner-lip midpoints where the marks have them, else the outer-lip midpoints.
// feature_points: (MPEG-4 FP, mark name) pairs, e.g. a corpus's or known_feature_points'.
// Fails naming what is missing when neither pair is among the marks.
Result<LipOpeningMarks> find_lip_opening_marks(const MarkLayout& layout,
                                               const std::vector<std::pair<std::string, std::string>>& feature_points);

// faces [T, P·dim] (coordinate-major, as VisualBasis) → opening [T]; NaN where a mark is.
Eigen::VectorXd lip_opening(const MarkLayout& layout, const LipOpeningMarks& marks, const Eigen::MatrixXd& faces);

}  // namespace avhmm
