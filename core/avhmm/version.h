// The library's version, shared by the CLI, the wasm module and the model files' provenance:
// the one place it is written (CMakeLists.txt reads it; a wasm test checks package.json).
#pragma once

namespace avhmm {

constexpr const char* kVersion = "0.1.0";

}  // namespace avhmm
