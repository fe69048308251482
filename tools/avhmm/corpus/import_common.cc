#include <algorithm>
#include <cmath>
#include <sstream>

#include "avhmm/corpus/importers.h"

namespace avhmm::corpus {

std::string strip_comment_lines(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line))
    if (line.empty() || line[0] != '#') out += line + "\n";
  return out;
}

std::vector<int> frames_inside(const std::vector<std::pair<double, double>>& intervals, int frames, double rate) {
  std::vector<int> out;
  for (int f = 0; f < frames; ++f) {
    const double a = f / rate, b = (f + 1) / rate;
    for (const auto& [start, end] : intervals) {
      if (a >= start - 1e-9 && b <= end + 1e-9) {
        out.push_back(f);
        break;
      }
    }
  }
  return out;
}

Eigen::MatrixXd interpolate_rows(const Eigen::Ref<const Eigen::MatrixXd>& x, double from, double to, Eigen::Index frames) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd out(frames, x.cols());
  for (Eigen::Index k = 0; k < frames; ++k) {
    const double pos = k / to * from;
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(pos), n - 1);
    const double w = std::min(pos - static_cast<double>(i), 1.0);
    out.row(k) = i + 1 < n ? ((1 - w) * x.row(i) + w * x.row(i + 1)).eval() : x.row(n - 1).eval();
  }
  return out;
}

}  // namespace avhmm::corpus
