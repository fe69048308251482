// Bindings of the core's small shared utilities (version, log-domain arithmetic).
#include <emscripten/bind.h>

#include <vector>

#include "avhmm/common/log_math.h"
#include "avhmm/version.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

std::string version() { return kVersion; }

emscripten::val log_sum_exp_js(const emscripten::val& values) {
  const std::vector<double> v = emscripten::convertJSArrayToNumberVector<double>(values);
  return result_to_js(log_sum_exp(Eigen::Map<const Eigen::VectorXd>(v.data(), v.size())));
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_common) {
  emscripten::function("version", &avhmm::wasm::version);
  emscripten::function("logSumExp", &avhmm::wasm::log_sum_exp_js);
}
