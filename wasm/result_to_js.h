// Converts core Status/Result values into the plain objects the ES wrapper unwraps:
// {ok: true, value} or {ok: false, message}. The wrapper throws a JS Error for the latter,
// so no C++ exception ever crosses the boundary.
#pragma once

#include <emscripten/val.h>

#include "avhmm/common/result.h"

namespace avhmm::wasm {

inline emscripten::val error_to_js(const Status& status) {
  emscripten::val out = emscripten::val::object();
  out.set("ok", false);
  out.set("message", status.message());
  return out;
}

inline emscripten::val value_to_js(emscripten::val value) {
  emscripten::val out = emscripten::val::object();
  out.set("ok", true);
  out.set("value", value);
  return out;
}

template <class T>
emscripten::val result_to_js(const Result<T>& result) {
  if (!result.ok()) return error_to_js(result.status());
  return value_to_js(emscripten::val(result.value()));
}

inline emscripten::val status_to_js(const Status& status) {
  if (!status.ok()) return error_to_js(status);
  return value_to_js(emscripten::val::undefined());
}

}  // namespace avhmm::wasm
