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

}  // namespace avhmm::corpus
