// The library's version, shared by the CLI, the wasm module and the model files' provenance.
#pragma once

namespace avhmm {

constexpr const char* kVersion = "0.1.0";

}  // namespace avhmm
