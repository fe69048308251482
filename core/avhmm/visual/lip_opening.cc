#include "avhmm/visual/lip_opening.h"

#include <cmath>

namespace avhmm {

Result<LipOpeningMarks> find_lip_opening_marks(const MarkLayout& layout,
                                               const std::vector<std::pair<std::string, std::string>>& feature_points) {
  const auto mark_of = [&](const char* fp) {
    for (const auto& [point, mark] : feature_points)
      if (point == fp) return layout.find(mark);
    return -1;
  };
  LipOpeningMarks out;
  out.upper = mark_of("2.2");
  out.lower = mark_of("2.3");
  if (out.upper >= 0 && out.lower >= 0) return out;
  out.inner = false;
  out.upper = mark_of("8.1");
  out.lower = mark_of("8.2");
  if (out.upper >= 0 && out.lower >= 0) return out;
  return Status::Error(
      "no lip opening: the marks have neither the inner-lip midpoints (MPEG-4 2.2 upper_lip_inner_mid, 2.3 "
      "lower_lip_inner_mid) nor the outer-lip midpoints (8.1 upper_lip_outer_mid, 8.2 lower_lip_outer_mid)");
}

Eigen::VectorXd lip_opening(const MarkLayout& layout, const LipOpeningMarks& marks, const Eigen::MatrixXd& faces) {
  Eigen::VectorXd out(faces.rows());
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    double sum = 0;
    for (int a = 0; a < layout.dim; ++a) {
      const double d = faces(t, layout.column(marks.upper, a)) - faces(t, layout.column(marks.lower, a));
      sum += d * d;
    }
    out(t) = std::sqrt(sum);  // NaN stays NaN
  }
  return out;
}

}  // namespace avhmm
