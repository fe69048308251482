// JSON form of a FapMapping, with checked reads (model_json helpers: nothing that throws).
#include "avhmm/fap/fap_mapping_json.h"

#include <cmath>

#include "avhmm/common/json_fields.h"

namespace avhmm {
namespace {

using Json = nlohmann::json;
using model_json::join_path;

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

struct SourceField {
  const char* key;
  double Fapu::*value;
  FapuSource Fapu::*source;
};
constexpr SourceField kFapuFields[] = {
    {"irisd0", &Fapu::irisd0, &Fapu::irisd0_source}, {"es0", &Fapu::es0, &Fapu::es0_source},
    {"ens0", &Fapu::ens0, &Fapu::ens0_source},       {"mns0", &Fapu::mns0, &Fapu::mns0_source},
    {"mw0", &Fapu::mw0, &Fapu::mw0_source},
};

Result<FapuSource> parse_source(const std::string& name, const std::string& path) {
  for (FapuSource s : {FapuSource::kMissing, FapuSource::kMeasured, FapuSource::kGiven, FapuSource::kMouthWidthRatio,
                       FapuSource::kMirroredCorner}) {
    if (name == fapu_source_name(s)) return s;
  }
  return Status::Error(path + " is \"" + name + "\", expected measured, given, mns0_per_mw0, mirrored_corner or missing");
}

// A finite number, or null (NaN).
Result<double> number_or_nan(const Json& v, const std::string& path) {
  if (v.is_null()) return Fapu::kNaN;
  if (!v.is_number()) return Status::Error(path + " is " + std::string(v.type_name()) + ", expected a number or null");
  const double d = v.get<double>();
  if (!std::isfinite(d)) return Status::Error(path + " is not finite");
  return d;
}

Result<std::array<int, 3>> read_int3(const Json& object, const std::string& parent, const char* key, int lo, int hi) {
  Result<const Json*> field = model_json::member(object, parent, key);
  if (!field.ok()) return field.status();
  const std::string path = join_path(parent, key);
  if (!(*field)->is_array() || (*field)->size() != 3) return Status::Error(path + " must be an array of 3 integers");
  std::array<int, 3> out{};
  for (int i = 0; i < 3; ++i) {
    const Json& v = (**field)[i];
    if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi) {
      return Status::Error(path + "[" + std::to_string(i) + "] must be an integer in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "]");
    }
    out[i] = static_cast<int>(v.get<std::int64_t>());
  }
  return out;
}

}  // namespace

Json fap_mapping_to_json(const FapMapping& mapping) {
  Json points = Json::array();
  for (const FeaturePointMark& p : mapping.points) points.push_back({{"fp", p.feature_point}, {"mark", p.mark}});
  Json neutral = Json::array();
  for (Eigen::Index i = 0; i < mapping.neutral.rows(); ++i) {
    neutral.push_back({number_or_null(mapping.neutral(i, 0)), number_or_null(mapping.neutral(i, 1)),
                       number_or_null(mapping.neutral(i, 2))});
  }
  Json fapu = Json::object();
  for (const SourceField& f : kFapuFields) {
    fapu[f.key] = number_or_null(mapping.fapu.*f.value);
    fapu[std::string(f.key) + "_source"] = fapu_source_name(mapping.fapu.*f.source);
  }
  return {{"mark_names", mapping.mark_names},
          {"dim", mapping.dim},
          {"axes", {{"source", mapping.axes.source}, {"sign", mapping.axes.sign}}},
          {"feature_points", points},
          {"neutral", neutral},
          {"fapu", fapu},
          {"faps", mapping.faps}};
}

Result<FapMapping> fap_mapping_from_json(const Json& section, std::string_view path_view) {
  const std::string path(path_view);
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, path));
  FapMapping mapping;
  Result<std::vector<std::string>> names = model_json::read_string_array(section, path, "mark_names");
  if (!names.ok()) return names.status();
  mapping.mark_names = *names;
  Result<std::int64_t> dim = model_json::read_int(section, path, "dim", 2, 3);
  if (!dim.ok()) return dim.status();
  mapping.dim = static_cast<int>(*dim);

  Result<const Json*> axes = model_json::member(section, path, "axes");
  if (!axes.ok()) return axes.status();
  Result<std::array<int, 3>> source = read_int3(**axes, join_path(path, "axes"), "source", -1, mapping.dim - 1);
  if (!source.ok()) return source.status();
  Result<std::array<int, 3>> sign = read_int3(**axes, join_path(path, "axes"), "sign", -1, 1);
  if (!sign.ok()) return sign.status();
  mapping.axes = {*source, *sign};
  for (int a = 0; a < 3; ++a) {
    if (mapping.axes.sign[a] == 0) return Status::Error(join_path(path, "axes.sign") + " entries must be -1 or 1");
  }

  Result<const Json*> points = model_json::member(section, path, "feature_points");
  if (!points.ok()) return points.status();
  if (!(*points)->is_array()) return Status::Error(join_path(path, "feature_points") + " must be an array");
  for (size_t i = 0; i < (*points)->size(); ++i) {
    const std::string item = join_path(path, "feature_points") + "[" + std::to_string(i) + "]";
    Result<std::string> fp = model_json::read_string((**points)[i], item, "fp");
    if (!fp.ok()) return fp.status();
    Result<std::string> mark = model_json::read_string((**points)[i], item, "mark");
    if (!mark.ok()) return mark.status();
    int index = -1;
    for (int m = 0; m < mapping.num_marks(); ++m) {
      if (mapping.mark_names[m] == *mark) index = m;
    }
    if (index < 0) return Status::Error(item + ".mark \"" + *mark + "\" is not in " + join_path(path, "mark_names"));
    if (mapping.find_point(*fp) >= 0) return Status::Error(item + ": feature point " + *fp + " is mapped twice");
    mapping.points.push_back({*fp, *mark, index});
  }

  Result<const Json*> neutral = model_json::member(section, path, "neutral");
  if (!neutral.ok()) return neutral.status();
  const std::string neutral_path = join_path(path, "neutral");
  if (!(*neutral)->is_array() || (*neutral)->size() != mapping.points.size()) {
    return Status::Error(neutral_path + " must be an array of " + std::to_string(mapping.points.size()) + " [x, y, z] rows");
  }
  mapping.neutral.resize(static_cast<Eigen::Index>(mapping.points.size()), 3);
  for (size_t i = 0; i < mapping.points.size(); ++i) {
    const Json& row = (**neutral)[i];
    if (!row.is_array() || row.size() != 3) return Status::Error(neutral_path + "[" + std::to_string(i) + "] must be [x, y, z]");
    for (int a = 0; a < 3; ++a) {
      Result<double> v = number_or_nan(row[a], neutral_path + "[" + std::to_string(i) + "][" + std::to_string(a) + "]");
      if (!v.ok()) return v.status();
      mapping.neutral(static_cast<Eigen::Index>(i), a) = *v;
    }
  }

  Result<const Json*> fapu = model_json::member(section, path, "fapu");
  if (!fapu.ok()) return fapu.status();
  const std::string fapu_path = join_path(path, "fapu");
  for (const SourceField& f : kFapuFields) {
    Result<const Json*> value = model_json::member(**fapu, fapu_path, f.key);
    if (!value.ok()) return value.status();
    Result<double> v = number_or_nan(**value, join_path(fapu_path, f.key));
    if (!v.ok()) return v.status();
    Result<std::string> source_name = model_json::read_string(**fapu, fapu_path, std::string(f.key) + "_source");
    if (!source_name.ok()) return source_name.status();
    Result<FapuSource> s = parse_source(*source_name, join_path(fapu_path, std::string(f.key) + "_source"));
    if (!s.ok()) return s.status();
    if (std::isfinite(*v) && !(*v > 0)) return Status::Error(join_path(fapu_path, f.key) + " must be positive");
    mapping.fapu.*f.value = *v;
    mapping.fapu.*f.source = *s;
  }
  mapping.faps = faps_defined_by(mapping);
  Status valid = validate_fap_mapping(mapping);
  if (!valid.ok()) return Status::Error(path + ": " + valid.message());
  return mapping;
}

}  // namespace avhmm
