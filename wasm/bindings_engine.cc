// Bindings of the live lip-sync engine (core/avhmm/engine) and of batch inversion over a
// whole signal, for the page: microphone blocks in, per video frame the visual parameters
// and FAP values out. Both take a ModelHandle (model_handle.h: the model parsed once, by
// the core's loader); the engine keeps what it needs, so the handle may be freed after.
//
// Per block nothing is allocated on the JS side or in the binding: samples are written by
// JS into a heap buffer (inputPointer), push(n) returns the number of frames it wrote into
// a heap output buffer (outputPointer) as records of `stride` doubles:
//   [index, time_s, visual o'_v [K], FAP value [68] (FAP id i at 2+K+i−1; NaN when absent),
//    ARKit blendshape weights [52], Oculus viseme weights [15] (NaN without FAPs)]
// The weights are the core's (fap/blendshapes.h, fap/visemes.h), computed here so a frame
// costs the page no extra call into the module.
// A negative return means failure and error() holds the core's message (the wrapper throws).
#include <emscripten/bind.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/visemes.h"
#include "avhmm/model/model.h"
#include "js_fields.h"
#include "model_handle.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

// {lag, history, iterations} → engine options: the model's own (LipSyncEngineOptions::ForModel)
// where absent. The bounds are the core's (StreamingInverter::Create: L, H >= 0, no upper
// bound: L at least the signal's length gives the batch result); at least one EM iteration
// per window, as the engine is documented.
Result<LipSyncEngineOptions> parse_engine_options(const val& js, const Model& model) {
  AVHMM_RETURN_IF_ERROR(JsFields::expect_object(js, "engine: options"));
  LipSyncEngineOptions o = LipSyncEngineOptions::ForModel(model);
  const JsFields f(js, "engine: option ");
  AVHMM_RETURN_IF_ERROR(f.integer("lag", &o.inversion.lag_frames, 0));
  AVHMM_RETURN_IF_ERROR(f.integer("history", &o.inversion.history_frames, 0));
  AVHMM_RETURN_IF_ERROR(f.integer("iterations", &o.inversion.em.max_iterations, 1));
  return o;
}

constexpr int kFapSlots = kNumFaps;
// Record slots after the visual parameters: FAPs, blendshape weights, viseme weights.
constexpr int kFrameSlots = kFapSlots + kNumArkitBlendshapes + kNumVisemes;

// Writes one record [index, time, visual, faps, blendshapes, visemes] at out (stride 2 + K + kFrameSlots).
void write_record(double* out, int64_t index, double time_s, const Eigen::Ref<const Eigen::VectorXd>& visual,
                  const std::optional<FapValues>& faps) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  out[0] = static_cast<double>(index);
  out[1] = time_s;
  const int K = static_cast<int>(visual.size());
  for (int k = 0; k < K; ++k) out[2 + k] = visual(k);
  double* fap_out = out + 2 + K;
  for (int i = 0; i < kFapSlots; ++i) fap_out[i] = faps && faps->present[i] ? faps->value[i] : kNaN;
  double* blendshape_out = fap_out + kFapSlots;
  double* viseme_out = blendshape_out + kNumArkitBlendshapes;
  if (!faps) {
    std::fill(blendshape_out, viseme_out + kNumVisemes, kNaN);
    return;
  }
  const BlendshapeWeights blendshapes = faps_to_blendshapes(*faps);
  std::copy(blendshapes.begin(), blendshapes.end(), blendshape_out);
  const VisemeWeights visemes = faps_to_visemes(*faps);
  std::copy(visemes.begin(), visemes.end(), viseme_out);
}

class Engine {
 public:
  Engine(const ModelHandle& handle, double sample_rate_hz, const val& options) {
    if (!handle.ok()) {
      error_ = "engine: the model did not load: " + handle.error();
      return;
    }
    const Model& model = handle.model();
    Result<LipSyncEngineOptions> parsed = parse_engine_options(options, model);
    if (!parsed.ok()) {
      error_ = parsed.message();
      return;
    }
    Result<LipSyncEngine> engine = LipSyncEngine::Create(model, sample_rate_hz, *parsed);
    if (!engine.ok()) {
      error_ = engine.message();
      return;
    }
    engine_.emplace(std::move(engine).value());
    stride_ = 2 + engine_->visual_dim() + kFrameSlots;
    input_.resize(4096);
    output_.resize(static_cast<size_t>(stride_) * 64);
  }

  std::string error() const { return error_; }
  int stride() const { return stride_; }
  int visual_dim() const { return engine_ ? engine_->visual_dim() : 0; }
  double latency_seconds() const { return engine_ ? engine_->latency_seconds() : 0; }
  double latency_frames() const { return engine_ ? engine_->latency_frames() : 0; }
  double frame_rate_hz() const { return engine_ ? engine_->frame_rate_hz() : 0; }
  double samples_until_next_frame() const {
    return engine_ ? static_cast<double>(engine_->samples_until_next_frame()) : 0;
  }

  // Byte offset of the input buffer, grown to at least n floats (only for a larger block).
  int input_pointer(int n) {
    if (n > static_cast<int>(input_.size())) input_.resize(static_cast<size_t>(n));
    return static_cast<int>(reinterpret_cast<uintptr_t>(input_.data()));
  }
  int input_capacity() const { return static_cast<int>(input_.size()); }
  int output_pointer() const { return static_cast<int>(reinterpret_cast<uintptr_t>(output_.data())); }

  // The first n floats of the input buffer → the number of records in the output buffer.
  int push(int n) {
    if (!engine_) return fail(error_.empty() ? "engine: not created" : error_);
    if (n < 0 || n > static_cast<int>(input_.size())) return fail("engine: bad block size " + std::to_string(n));
    const Status s = engine_->push(input_.data(), static_cast<size_t>(n));
    if (!s.ok()) return fail(s.message());
    return collect();
  }

  int finish() {
    if (!engine_) return fail(error_.empty() ? "engine: not created" : error_);
    const Status s = engine_->finish();
    if (!s.ok()) return fail(s.message());
    return collect();
  }

  void reset() {
    if (engine_) engine_->reset();
  }

 private:
  int fail(const std::string& message) {
    error_ = message;
    return -1;
  }

  int collect() {
    const size_t n = engine_->frames_ready();
    if (n * stride_ > output_.size()) output_.resize(n * stride_);
    for (size_t i = 0; i < n; ++i) {
      const LipSyncFrame frame = engine_->take_frame();
      write_record(output_.data() + i * stride_, frame.index, frame.time_s, frame.visual, frame.faps);
    }
    return static_cast<int>(n);
  }

  std::string error_;
  std::optional<LipSyncEngine> engine_;
  int stride_ = 0;
  std::vector<float> input_;
  std::vector<double> output_;
};

// Batch HMM inversion (what `avhmm invert` computes) of a whole signal:
// {frames T, dim K, stride, data: Float64Array [T·stride]} in the engine's record layout.
val invert_batch_js(const ModelHandle& handle, const val& samples, double sample_rate_hz, const val& options) {
  if (!handle.ok()) return error_to_js(Status::Error("invert: the model did not load: " + handle.error()));
  const Model& model = handle.model();
  OfflineLipSyncOptions batch = OfflineLipSyncOptions::ForModel(model);  // the model's smoothing, as the CLI
  if (Status s = JsFields::expect_object(options, "invert: options"); !s.ok()) return error_to_js(s);
  const JsFields f(options, "invert: option ");
  if (Status s = f.integer("iterations", &batch.em.max_iterations, 1); !s.ok()) return error_to_js(s);
  // tolerance < 0 runs exactly `iterations` EM updates (benchmarks).
  if (Status s = f.number("tolerance", &batch.em.tolerance); !s.ok()) return error_to_js(s);
  const std::vector<float> x = emscripten::convertJSArrayToNumberVector<float>(samples);
  auto frames = lip_sync_offline(model, x.data(), x.size(), sample_rate_hz, batch);
  if (!frames.ok()) return error_to_js(Status::Error("invert: " + frames.message()));
  const Eigen::MatrixXd& visual = frames->visual;
  const int K = static_cast<int>(visual.cols());
  const int stride = 2 + K + kFrameSlots;
  std::vector<double> data(static_cast<size_t>(visual.rows()) * stride);
  const double rate = frames->frame_rate_hz;
  for (Eigen::Index t = 0; t < visual.rows(); ++t) {
    std::optional<FapValues> faps;
    if (!frames->faps.empty()) faps = frames->faps[static_cast<size_t>(t)];
    write_record(data.data() + t * stride, t, static_cast<double>(t) / rate, visual.row(t).transpose(), faps);
  }
  val out = val::object();
  out.set("frames", static_cast<double>(visual.rows()));
  out.set("dim", K);
  out.set("stride", stride);
  out.set("frameRateHz", rate);
  out.set("data", val::global("Float64Array").new_(val(emscripten::typed_memory_view(data.size(), data.data()))));
  return value_to_js(out);
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_engine) {
  using avhmm::wasm::Engine;
  emscripten::class_<Engine>("LipSyncEngine")
      .constructor<const avhmm::wasm::ModelHandle&, double, const emscripten::val&>()
      .function("error", &Engine::error)
      .function("stride", &Engine::stride)
      .function("visualDim", &Engine::visual_dim)
      .function("latencySeconds", &Engine::latency_seconds)
      .function("latencyFrames", &Engine::latency_frames)
      .function("frameRateHz", &Engine::frame_rate_hz)
      .function("samplesUntilNextFrame", &Engine::samples_until_next_frame)
      .function("inputPointer", &Engine::input_pointer)
      .function("inputCapacity", &Engine::input_capacity)
      .function("outputPointer", &Engine::output_pointer)
      .function("push", &Engine::push)
      .function("finish", &Engine::finish)
      .function("reset", &Engine::reset);
  emscripten::function("invertBatch", &avhmm::wasm::invert_batch_js);
}
