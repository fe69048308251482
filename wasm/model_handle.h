// The model as it crosses into wasm: NAME.json's text and NAME.bin's bytes are parsed once,
// by the core's load_model (the CLI's validation), into a ModelHandle (JS: loadModel), which
// the engine, batch inversion and scoring bindings then take. The handle also holds the
// model's info, the one shape every JS caller sees (bindings_model.cc).
#pragma once

#include <emscripten/val.h>

#include <string>

#include "avhmm/model/model.h"

namespace avhmm::wasm {

class ModelHandle {
 public:
  // blob: a Uint8Array. A failure leaves error() non-empty and ok() false.
  ModelHandle(const std::string& json, const emscripten::val& blob);

  bool ok() const { return error_.empty(); }
  std::string error() const { return error_; }
  const Model& model() const { return model_; }
  // {numStates, numMixtures, covariance, context, …, mfcc {sampleRateHz, …}, basis, provenance}
  // (bindings_model.cc); an empty object after a failed load.
  emscripten::val info() const { return info_; }

 private:
  Model model_;
  std::string error_;
  emscripten::val info_ = emscripten::val::object();
};

// How many model files this module has parsed: every parse is a ModelHandle's. For the tests
// that check a session parses its model once (tests/wasm/model_session.test.mjs).
int model_parse_count();

}  // namespace avhmm::wasm
