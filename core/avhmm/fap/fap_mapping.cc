// Building and checking a FapMapping: mark lookup, axis conversion of the neutral face,
// FAPU measurement, and the list of FAPs the mapped points define.
#include "avhmm/fap/fap_mapping.h"

#include <cmath>

namespace avhmm {
namespace {

// A feature point id of ISO/IEC 14496-2's FDP set: "G.N" with group G in 2..11 and
// index N in 1..16 (e.g. "8.3", "2.10", "9.15"). Points no supported FAP uses (the nose
// tip 9.3, the tongue 6.1, …) are kept but define no FAP.
// A small decimal number without sign or leading zero, or −1.
int parse_small_number(const std::string& digits) {
  if (digits.empty() || digits.size() > 2 || digits[0] == '0') return -1;
  int n = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
    n = n * 10 + (c - '0');
  }
  return n;
}

bool is_known_feature_point(const std::string& fp) {
  const size_t dot = fp.find('.');
  if (dot == std::string::npos) return false;
  const int group = parse_small_number(fp.substr(0, dot)), index = parse_small_number(fp.substr(dot + 1));
  return group >= 2 && group <= 11 && index >= 1 && index <= 16;
}

}  // namespace

std::vector<int> faps_defined_by(const FapMapping& mapping) {
  std::vector<int> ids;
  for (const FapInfo& fap : supported_faps()) {
    if (mapping.find_point(fap.feature_point) < 0 || !mapping.axes.has(fap.axis)) continue;
    if (!std::isfinite(mapping.fapu.unit(fap.unit))) continue;
    ids.push_back(fap.id);
  }
  return ids;
}

int FapMapping::find_point(const std::string& feature_point) const {
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].feature_point == feature_point) return static_cast<int>(i);
  }
  return -1;
}

Result<FapMapping> make_fap_mapping(const std::vector<std::string>& mark_names, int dim, const AxisMap& axes,
                                    const std::vector<std::pair<std::string, std::string>>& feature_points,
                                    const Eigen::Ref<const Eigen::VectorXd>& neutral_face,
                                    const FapuOptions& fapu_options) {
  if (dim != 2 && dim != 3) return Status::Error("fap mapping: dim must be 2 or 3, got " + std::to_string(dim));
  const int num_marks = static_cast<int>(mark_names.size());
  if (neutral_face.size() != static_cast<Eigen::Index>(num_marks) * dim) {
    return Status::Error("fap mapping: the neutral face has " + std::to_string(neutral_face.size()) +
                         " values, expected " + std::to_string(num_marks * dim) + " (" + std::to_string(num_marks) +
                         " marks × " + std::to_string(dim) + ")");
  }
  for (int a = 0; a < 3; ++a) {
    if (axes.source[a] >= dim || axes.source[a] < -1 || (axes.sign[a] != 1 && axes.sign[a] != -1)) {
      return Status::Error("fap mapping: axis map for MPEG-4 axis " + std::to_string(a) + " (source " +
                           std::to_string(axes.source[a]) + ", sign " + std::to_string(axes.sign[a]) +
                           ") does not fit " + std::to_string(dim) + "-D marks");
    }
  }
  if (!axes.has(0) || !axes.has(1)) return Status::Error("fap mapping: the axis map must give MPEG-4 x and y");

  FapMapping mapping;
  mapping.mark_names = mark_names;
  mapping.dim = dim;
  mapping.axes = axes;
  for (const auto& [fp, mark] : feature_points) {
    if (!is_known_feature_point(fp)) return Status::Error("fap mapping: unknown MPEG-4 feature point \"" + fp + "\"");
    if (mapping.find_point(fp) >= 0) return Status::Error("fap mapping: feature point " + fp + " is mapped twice");
    int index = -1;
    for (int i = 0; i < num_marks; ++i) {
      if (mark_names[i] == mark) index = i;
    }
    if (index < 0) return Status::Error("fap mapping: feature point " + fp + " names mark \"" + mark + "\", which the corpus does not have");
    mapping.points.push_back({fp, mark, index});
  }
  if (mapping.points.empty()) return Status::Error("fap mapping: no mark is mapped to an MPEG-4 feature point");

  const int num_points = static_cast<int>(mapping.points.size());
  mapping.neutral = Eigen::MatrixXd::Constant(num_points, 3, Fapu::kNaN);
  std::vector<std::string> names;
  for (int i = 0; i < num_points; ++i) {
    names.push_back(mapping.points[i].feature_point);
    for (int a = 0; a < 3; ++a) {
      if (!axes.has(a)) continue;
      const double v = neutral_face(axes.source[a] * num_marks + mapping.points[i].mark_index);
      if (!std::isfinite(v)) {
        return Status::Error("fap mapping: the neutral face's mark \"" + mapping.points[i].mark + "\" (FP " +
                             names.back() + ") is not finite");
      }
      mapping.neutral(i, a) = axes.sign[a] * v;
    }
  }
  Result<Fapu> fapu = measure_fapu(names, mapping.neutral, fapu_options);
  if (!fapu.ok()) return fapu.status();
  mapping.fapu = *fapu;
  mapping.faps = faps_defined_by(mapping);
  if (mapping.faps.empty()) return Status::Error("fap mapping: the mapped feature points define no supported FAP");
  return mapping;
}

std::vector<std::pair<std::string, std::string>> known_feature_points(const std::vector<std::string>& mark_names) {
  // Left/right are the subject's own (MPEG-4's), as in docs/corpus.md and GRID's _L/_R.
  static const char* const kAliases[][2] = {
      {"lip_corner_left", "8.3"}, {"lip_corner_right", "8.4"},
      {"upper_lip_outer_mid", "8.1"}, {"lower_lip_outer_mid", "8.2"},
      {"upper_lip_inner_mid", "2.2"}, {"lower_lip_inner_mid", "2.3"},
      {"inner_lip_corner_left", "2.4"}, {"inner_lip_corner_right", "2.5"},
      {"upper_lip_outer_left", "8.5"}, {"upper_lip_outer_right", "8.6"},
      {"lower_lip_outer_left", "8.7"}, {"lower_lip_outer_right", "8.8"},
      {"upper_lip_inner_left", "2.6"}, {"upper_lip_inner_right", "2.7"},
      {"lower_lip_inner_left", "2.8"}, {"lower_lip_inner_right", "2.9"},
      {"upper_lip_peak_right", "8.9"}, {"upper_lip_peak_left", "8.10"},
      {"chin", "2.1"}, {"chin_boss", "2.10"}, {"nose_base", "9.15"}, {"subnasale", "9.15"},
      // GRID mouth subset (the mouth/ID.csv files beside its landmarks): iBUG 54, 48, 51, 57, 62, 66, 8.
      {"lcorner_L", "8.3"}, {"lcorner_R", "8.4"}, {"ulip_outer", "8.1"}, {"llip_outer", "8.2"},
      {"ulip_inner", "2.2"}, {"llip_inner", "2.3"},
  };
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const std::string& name : mark_names) {
    for (const auto& alias : kAliases) {
      if (name != alias[0]) continue;
      bool taken = false;
      for (const auto& pair : pairs) taken = taken || pair.first == alias[1];
      if (!taken) pairs.emplace_back(alias[1], name);
    }
  }
  return pairs;
}

Status validate_fap_mapping(const FapMapping& mapping) {
  if (mapping.dim != 2 && mapping.dim != 3) return Status::Error("fap mapping: dim must be 2 or 3");
  const int num_points = static_cast<int>(mapping.points.size());
  if (num_points == 0) return Status::Error("fap mapping: no feature points");
  if (mapping.neutral.rows() != num_points || mapping.neutral.cols() != 3) {
    return Status::Error("fap mapping: neutral must be [" + std::to_string(num_points) + ", 3]");
  }
  for (int a = 0; a < 3; ++a) {
    if (mapping.axes.source[a] >= mapping.dim || mapping.axes.source[a] < -1) {
      return Status::Error("fap mapping: axis map source " + std::to_string(mapping.axes.source[a]) + " out of range");
    }
  }
  for (const FeaturePointMark& point : mapping.points) {
    if (!is_known_feature_point(point.feature_point)) return Status::Error("fap mapping: unknown feature point \"" + point.feature_point + "\"");
    if (point.mark_index < 0 || point.mark_index >= mapping.num_marks()) {
      return Status::Error("fap mapping: feature point " + point.feature_point + " has mark index " +
                           std::to_string(point.mark_index) + " outside 0.." + std::to_string(mapping.num_marks() - 1));
    }
  }
  for (int id : mapping.faps) {
    const FapInfo* fap = find_fap(id);
    if (!fap) return Status::Error("fap mapping: FAP " + std::to_string(id) + " is not supported");
    const int row = mapping.find_point(fap->feature_point);
    if (row < 0 || !mapping.axes.has(fap->axis) || !std::isfinite(mapping.neutral(row, fap->axis))) {
      return Status::Error(std::string("fap mapping: FAP ") + std::to_string(id) + " (" + fap->name + ") needs FP " +
                           fap->feature_point + " with its axis");
    }
    const double unit = mapping.fapu.unit(fap->unit);
    if (!(unit > 0) || !std::isfinite(unit)) {
      return Status::Error(std::string("fap mapping: FAP ") + fap->name + " needs a positive FAPU " + fap_unit_name(fap->unit));
    }
  }
  return Status::Ok();
}

}  // namespace avhmm
