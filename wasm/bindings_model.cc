// Bindings of the model file (core/avhmm/model): a model loaded from its file form (JSON
// text + blob bytes) by the core's load_model — the same validation as the CLI — held in a
// handle whose summary is the object `avhmm info --json` prints.
#include <emscripten/bind.h>

#include <string>
#include <string_view>
#include <vector>

#include "avhmm/model/model.h"
#include "avhmm/model/model_summary.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

class ModelHandle {
 public:
  // blob: a Uint8Array. A failure leaves error() non-empty.
  ModelHandle(const std::string& json, const val& blob) {
    // One copy into wasm memory (TypedArray.set), not a JS call per byte: blobs are MBs.
    std::vector<uint8_t> bytes(blob["length"].as<std::size_t>());
    val(emscripten::typed_memory_view(bytes.size(), bytes.data())).call<void>("set", blob);
    Result<Model> model = load_model(json, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    if (!model.ok()) {
      error_ = model.message();
      return;
    }
    summary_ = model_summary(*model).dump();
    model_ = std::move(*model);
  }

  std::string error() const { return error_; }
  // model_summary() as JSON text ("" after a failed load).
  std::string summary_json() const { return summary_; }

 private:
  Model model_;
  std::string error_;
  std::string summary_;
};

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_model) {
  emscripten::class_<avhmm::wasm::ModelHandle>("ModelHandle")
      .constructor<const std::string&, const emscripten::val&>()
      .function("error", &avhmm::wasm::ModelHandle::error)
      .function("summaryJson", &avhmm::wasm::ModelHandle::summary_json);
}
