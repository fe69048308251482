// Bindings of the MPEG-4 FAP stage (core/avhmm/fap): the supported FAP table, .fap text
// parsing, FAP mappings from mark names, and marks → FAPs / .fap text. Mappings cross
// the boundary as their JSON text (fap_mapping_json.h), as in the model file.
#include <emscripten/bind.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "avhmm/fap/fap_compute.h"
#include "avhmm/fap/fap_mapping_json.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

val fap_table_js() {
  val out = val::array();
  for (const FapInfo& fap : supported_faps()) {
    val entry = val::object();
    entry.set("id", fap.id);
    entry.set("name", std::string(fap.name));
    entry.set("unit", std::string(fap_unit_name(fap.unit)));
    entry.set("bidirectional", fap.bidirectional);
    entry.set("axis", fap.axis);
    entry.set("sign", fap.sign);
    entry.set("featurePoint", std::string(fap.feature_point));
    entry.set("jawRelative", fap.jaw_relative);
    entry.set("min", fap.min_value);
    entry.set("max", fap.max_value);
    out.call<void>("push", entry);
  }
  return out;
}

// {name, frameRateHz, frames: [{number, faps: {id: value}, viseme?, expression?}], warnings}:
// FAPs 1 and 2 appear in `faps` as arrays of their fields (file order) and as the objects
// viseme {select1, select2, blend, def} and expression {select1, intensity1, select2,
// intensity2, initFace, def}; warnings [{fap, field, kind: "out-of-range" | "rounded",
// count, firstAt, firstValue, min, max, message}].
val stream_to_js(const FapStream& stream) {
  val out = val::object();
  out.set("name", stream.name);
  out.set("frameRateHz", stream.frame_rate_hz);
  val frames = val::array();
  for (const FapFrame& frame : stream.frames) {
    val f = val::object();
    f.set("number", frame.number);
    val faps = val::object();
    for (int id = 1; id <= kNumFaps; ++id) {
      if (!frame.present[id - 1]) continue;
      if (id == 1) {
        const FapViseme& v = frame.viseme;
        faps.set(id, val::array(std::vector<int>{v.select1, v.select2, v.blend, v.def}));
        val viseme = val::object();
        viseme.set("select1", v.select1);
        viseme.set("select2", v.select2);
        viseme.set("blend", v.blend);
        viseme.set("def", v.def);
        f.set("viseme", viseme);
      } else if (id == 2) {
        const FapExpression& e = frame.expression;
        faps.set(id, val::array(std::vector<int>{e.select1, e.intensity1, e.select2, e.intensity2, e.init_face, e.def}));
        val expression = val::object();
        expression.set("select1", e.select1);
        expression.set("intensity1", e.intensity1);
        expression.set("select2", e.select2);
        expression.set("intensity2", e.intensity2);
        expression.set("initFace", e.init_face);
        expression.set("def", e.def);
        f.set("expression", expression);
      } else {
        faps.set(id, frame.value[id - 1]);
      }
    }
    f.set("faps", faps);
    frames.call<void>("push", f);
  }
  out.set("frames", frames);
  val warnings = val::array();
  for (const FapValueWarning& w : stream.warnings) {
    val entry = val::object();
    entry.set("fap", w.fap_id);
    entry.set("field", w.field);
    entry.set("kind", std::string(w.kind == FapValueWarning::Kind::kOutOfRange ? "out-of-range" : "rounded"));
    entry.set("count", w.count);
    entry.set("firstAt", w.first_at);
    entry.set("firstValue", w.first_value);
    entry.set("min", w.min_value);
    entry.set("max", w.max_value);
    entry.set("message", describe_fap_warning(w));
    warnings.call<void>("push", entry);
  }
  out.set("warnings", warnings);
  return out;
}

val parse_fap_js(const std::string& text, const std::string& source) {
  Result<FapStream> stream = parse_fap_text(text, source);
  if (!stream.ok()) return error_to_js(stream.status());
  return value_to_js(stream_to_js(*stream));
}

Result<FapMapping> mapping_from_text(const std::string& json_text) {
  const nlohmann::json json = nlohmann::json::parse(json_text, nullptr, false);
  if (json.is_discarded()) return Status::Error("fap mapping: not valid JSON");
  if (json.is_object() && json.contains("fap_mapping")) return fap_mapping_from_json(json["fap_mapping"], "fap_mapping");
  if (json.is_object() && (json.contains("hmm") || json.contains("format_version"))) {
    return Status::Error("the model has no FAP mapping (its corpus names no MPEG-4 lip feature points)");
  }
  return fap_mapping_from_json(json, "fap_mapping");
}

Result<AxisMap> axes_from_name(const std::string& name, int dim) {
  if (name == "image") return AxisMap::image();
  if (name == "mpeg4") return AxisMap::mpeg4(dim);
  if (name == "ema") return AxisMap::haskins_ema();
  return Status::Error("axes must be image, mpeg4 or ema, got \"" + name + "\"");
}

// The mapping of marks `names` recognised by name (known_feature_points), as JSON text.
val auto_fap_mapping_js(const val& names_js, int dim, const std::string& axes_name, const val& neutral_js) {
  const auto names = emscripten::vecFromJSArray<std::string>(names_js);
  const std::vector<double> neutral = emscripten::convertJSArrayToNumberVector<double>(neutral_js);
  Result<AxisMap> axes = axes_from_name(axes_name, dim);
  if (!axes.ok()) return error_to_js(axes.status());
  Result<FapMapping> mapping = make_fap_mapping(names, dim, *axes, known_feature_points(names),
                                                Eigen::Map<const Eigen::VectorXd>(neutral.data(), neutral.size()));
  if (!mapping.ok()) return error_to_js(mapping.status());
  return value_to_js(val(fap_mapping_to_json(*mapping).dump()));
}

// FAP values of one face vector [P·dim]: {id: value} (real-valued, in FAPU).
val compute_faps_js(const std::string& mapping_json, const val& face_js) {
  Result<FapMapping> mapping = mapping_from_text(mapping_json);
  if (!mapping.ok()) return error_to_js(mapping.status());
  const std::vector<double> face = emscripten::convertJSArrayToNumberVector<double>(face_js);
  Result<FapValues> values = compute_faps(*mapping, Eigen::Map<const Eigen::VectorXd>(face.data(), face.size()));
  if (!values.ok()) return error_to_js(values.status());
  val out = val::object();
  for (int id : mapping->faps) out.set(id, values->get(id));
  return value_to_js(out);
}

// The .fap text of faces [T, P·dim] given row-major (frame after frame).
val fap_text_from_marks_js(const std::string& mapping_json, const val& faces_js, int frames, double frame_rate_hz,
                           const std::string& name) {
  Result<FapMapping> mapping = mapping_from_text(mapping_json);
  if (!mapping.ok()) return error_to_js(mapping.status());
  const std::vector<double> faces = emscripten::convertJSArrayToNumberVector<double>(faces_js);
  if (frames <= 0 || faces.size() != static_cast<size_t>(frames) * mapping->face_size()) {
    return error_to_js(Status::Error("fapTextFromMarks: " + std::to_string(faces.size()) + " values are not " +
                                     std::to_string(frames) + " frames × " + std::to_string(mapping->face_size())));
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> matrix(
      faces.data(), frames, mapping->face_size());
  return result_to_js(marks_to_fap_text(*mapping, matrix, frame_rate_hz, name));
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_fap) {
  emscripten::function("fapTable", &avhmm::wasm::fap_table_js);
  emscripten::function("parseFap", &avhmm::wasm::parse_fap_js);
  emscripten::function("autoFapMapping", &avhmm::wasm::auto_fap_mapping_js);
  emscripten::function("computeFaps", &avhmm::wasm::compute_faps_js);
  emscripten::function("fapTextFromMarks", &avhmm::wasm::fap_text_from_marks_js);
}
