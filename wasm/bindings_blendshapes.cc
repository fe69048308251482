// Bindings of FAPs → ARKit blendshape and Oculus viseme weights (core/avhmm/fap/blendshapes.h,
// visemes.h) for one frame, as the player page needs them for .fap files. The engine's frames
// carry the same weights already (bindings_engine.cc computes them into each record).
// FAPs cross as the frames' object {id: value in FAPU}; entries that are not numbers (FAP 1
// and 2 of parsed .fap frames are arrays) are ignored.
#include <emscripten/bind.h>

#include <cmath>
#include <string>

#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/visemes.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

Result<FapValues> faps_from_js(const val& js, const char* what) {
  if (js.isUndefined() || js.isNull() || js.typeOf().as<std::string>() != "object") {
    return Status::Error(std::string(what) + ": expected the FAPs as an object {id: value}");
  }
  FapValues faps;
  for (int id = 1; id <= kNumFaps; ++id) {
    const val v = js[id];
    if (v.typeOf().as<std::string>() != "number") continue;
    const double value = v.as<double>();
    if (!std::isfinite(value)) {
      return Status::Error(std::string(what) + ": FAP " + std::to_string(id) + " is " + std::to_string(value) +
                           ", expected a finite number (FAPU)");
    }
    faps.set(id, value);
  }
  return faps;
}

template <size_t N>
val names_to_js(const std::array<const char*, N>& names) {
  val out = val::array();
  for (const char* name : names) out.call<void>("push", std::string(name));
  return out;
}

template <size_t N>
val weights_to_js(const std::array<const char*, N>& names, const std::array<double, N>& weights) {
  val out = val::object();
  for (size_t i = 0; i < N; ++i) out.set(names[i], weights[i]);
  return out;
}

val blendshape_names_js() { return names_to_js(arkit_blendshape_names()); }
val viseme_names_js() { return names_to_js(viseme_names()); }

val faps_to_blendshapes_js(const val& faps_js) {
  Result<FapValues> faps = faps_from_js(faps_js, "fapsToBlendshapes");
  if (!faps.ok()) return error_to_js(faps.status());
  return value_to_js(weights_to_js(arkit_blendshape_names(), faps_to_blendshapes(*faps)));
}

val faps_to_visemes_js(const val& faps_js) {
  Result<FapValues> faps = faps_from_js(faps_js, "fapsToVisemes");
  if (!faps.ok()) return error_to_js(faps.status());
  return value_to_js(weights_to_js(viseme_names(), faps_to_visemes(*faps)));
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_blendshapes) {
  emscripten::function("blendshapeNames", &avhmm::wasm::blendshape_names_js);
  emscripten::function("visemeNames", &avhmm::wasm::viseme_names_js);
  emscripten::function("fapsToBlendshapes", &avhmm::wasm::faps_to_blendshapes_js);
  emscripten::function("fapsToVisemes", &avhmm::wasm::faps_to_visemes_js);
}
