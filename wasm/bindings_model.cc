// Bindings of the model file (core/avhmm/model): a model loaded from its file form (JSON
// text + blob bytes) by the core's load_model — the same validation as the CLI — held in a
// ModelHandle that the engine, batch inversion and scoring bindings take, so a session
// parses its model once.
//
// The handle's info() is the one model description JS sees (the wrapper's model.info, the
// page's, the npm package's ModelInfo): `avhmm info --json` (model_summary) with its keys in
// camelCase, states/mixtures as numStates/numMixtures, visualDim the K of the track the
// engine emits (the HMM's visual block is (1 + visualDeltas)·K), and what the page shows
// beside it: latencyMs of the live engine at the model's lag, frameRateHz, hasFaps, and the
// provenance's corpus, toolVersion and date.
#include "model_handle.h"

#include <emscripten/bind.h>

#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "avhmm/common/option_fields.h"
#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/model/model_summary.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

int parse_count = 0;

// A JSON value as a JS value, object keys in camelCase.
val to_js(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return val::null();
    case nlohmann::json::value_t::boolean: return val(j.get<bool>());
    case nlohmann::json::value_t::string: return val(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      val out = val::array();
      for (const auto& e : j) out.call<void>("push", to_js(e));
      return out;
    }
    case nlohmann::json::value_t::object: {
      val out = val::object();
      for (const auto& [key, value] : j.items()) out.set(camel_case_field(key), to_js(value));
      return out;
    }
    default: return val(j.get<double>());  // the number types
  }
}

val model_info(const Model& m) {
  nlohmann::json summary = model_summary(m);
  summary["num_states"] = summary["states"];
  summary["num_mixtures"] = summary["mixtures"];
  summary.erase("states");
  summary.erase("mixtures");
  summary["visual_dim"] = m.av.track_dim();
  val info = to_js(summary);
  const int lag = LipSyncEngineOptions::ForModel(m).inversion.lag_frames;
  info.set("latencyMs", 1000 * streaming_latency_seconds(m, lag));
  info.set("frameRateHz", m.mfcc.frame_rate_hz);
  info.set("hasFaps", m.fap.has_value());
  info.set("corpus", m.provenance.corpus);
  info.set("toolVersion", m.provenance.tool_version);
  info.set("date", m.provenance.date);
  return info;
}

}  // namespace

ModelHandle::ModelHandle(const std::string& json, const val& blob) {
  ++parse_count;
  // One copy into wasm memory (TypedArray.set), not a JS call per byte: blobs are MBs.
  std::vector<uint8_t> bytes(blob["length"].as<std::size_t>());
  val(emscripten::typed_memory_view(bytes.size(), bytes.data())).call<void>("set", blob);
  Result<Model> model = load_model(json, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  if (!model.ok()) {
    error_ = model.message();
    return;
  }
  model_ = std::move(*model);
  info_ = model_info(model_);
}

int model_parse_count() { return parse_count; }

}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_model) {
  emscripten::class_<avhmm::wasm::ModelHandle>("ModelHandle")
      .constructor<const std::string&, const emscripten::val&>()
      .function("error", &avhmm::wasm::ModelHandle::error)
      .function("info", &avhmm::wasm::ModelHandle::info);
  // For the tests only (the wrapper does not expose it): raw.modelParseCount().
  emscripten::function("modelParseCount", &avhmm::wasm::model_parse_count);
}
