// How one fuzzer input holds a model file: the JSON text, a NUL byte, then the blob.
// (A NUL cannot occur in valid JSON text, so every valid pair has exactly one encoding.)
#pragma once

#include <string>
#include <string_view>

namespace avhmm::fuzz {

struct ModelInput {
  std::string_view json;
  std::string_view blob;
};

inline ModelInput split_input(std::string_view input) {
  const std::size_t nul = input.find('\0');
  if (nul == std::string_view::npos) return {input, {}};
  return {input.substr(0, nul), input.substr(nul + 1)};
}

inline std::string join_input(const std::string& json, const std::string& blob) {
  return json + std::string(1, '\0') + blob;
}

}  // namespace avhmm::fuzz
