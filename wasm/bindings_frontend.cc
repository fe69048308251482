// Bindings of the audio front end (core/avhmm/frontend): a streaming front end (MFCC, then
// optional ±tc context stacking) for microphone blocks, and the offline MFCC of a signal.
// Options cross as a plain JS object with the MfccOptions fields in camelCase (read by
// their field table, MfccOptions::Fields) plus `context`. Samples enter through a heap
// buffer the JS side writes into (inputView), so a push allocates nothing in the wasm heap
// once the buffer has reached the block size.
#include <emscripten/bind.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "avhmm/frontend/context.h"
#include "avhmm/frontend/mfcc.h"
#include "js_fields.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

struct ParsedOptions {
  MfccOptions mfcc;
  int context = 0;
};

// The MfccOptions fields JS reads (their table, MfccOptions::Fields, in camelCase) and
// `context`; an unknown key is an error, so a misspelt option does not silently keep its
// default. validate() then checks the values, naming the field.
Result<ParsedOptions> parse_options(const val& js) {
  ParsedOptions out;
  AVHMM_RETURN_IF_ERROR(JsFields::expect_object(js, "front end: options"));
  const JsFields f(js, "front end: option ");
  std::vector<std::string> known = js_option_keys<MfccOptions>();
  known.push_back("context");
  AVHMM_RETURN_IF_ERROR(f.only(known));
  AVHMM_RETURN_IF_ERROR(read_option_fields(f, out.mfcc));
  AVHMM_RETURN_IF_ERROR(f.integer("context", &out.context));
  AVHMM_RETURN_IF_ERROR(validate(out.mfcc));
  return out;
}

// Streaming MFCC (+ context). Construction cannot fail in embind, so a bad configuration
// is reported by error() and the wrapper throws it.
class FrontEnd {
 public:
  explicit FrontEnd(const val& options) {
    Result<ParsedOptions> parsed = parse_options(options);
    if (!parsed.ok()) {
      error_ = parsed.message();
      return;
    }
    Result<MfccStream> mfcc = MfccStream::Create(parsed->mfcc);
    if (!mfcc.ok()) {
      error_ = mfcc.message();
      return;
    }
    options_ = parsed->mfcc;
    mfcc_.emplace(std::move(mfcc).value());
    if (parsed->context > 0) {
      Result<ContextStream> context = ContextStream::Create(mfcc_->num_coefficients(), ContextWindow::symmetric(parsed->context));
      if (!context.ok()) {
        error_ = context.message();
        return;
      }
      context_.emplace(std::move(context).value());
    }
    frame_.resize(mfcc_->num_coefficients());
    stacked_.resize(dim());
    input_.resize(4096);
  }

  std::string error() const { return error_; }
  int dim() const { return context_ ? context_->output_dim() : mfcc_->num_coefficients(); }

  // A view of the heap input buffer, at least n floats (grows only for a larger block).
  val input_view(int n) {
    if (n > static_cast<int>(input_.size())) input_.resize(static_cast<size_t>(n));
    return val(emscripten::typed_memory_view(static_cast<size_t>(n), input_.data()));
  }

  // Accepts the first n floats of the input buffer; the value is the number of ready frames
  // (so the wrapper skips takeFrames when there are none).
  val accept(int n) {
    if (n < 0 || n > static_cast<int>(input_.size())) return error_to_js(Status::Error("front end: bad block size"));
    Status s = mfcc_->accept(input_.data(), static_cast<size_t>(n));
    if (s.ok()) s = move_to_context();
    return s.ok() ? value_to_js(val(frames_ready())) : error_to_js(s);
  }

  val finish() {
    Status s = mfcc_->finish();
    if (s.ok()) s = move_to_context();
    if (s.ok() && context_) s = context_->finish();
    return s.ok() ? value_to_js(val(frames_ready())) : error_to_js(s);
  }

  double frames_ready() const {
    return static_cast<double>(context_ ? context_->frames_ready() : static_cast<int64_t>(mfcc_->frames_ready()));
  }

  void reset() {
    mfcc_->reset();
    if (context_) context_->reset();
  }

  // Takes every ready frame: {firstFrame, count, dim, data: Float64Array [count·dim]}.
  val take_frames() {
    const int D = dim();
    output_.clear();
    double first = 0;
    if (context_) {
      first = static_cast<double>(context_->next_output_frame());
      Eigen::Map<Eigen::VectorXd> out(stacked_.data(), D);
      while (context_->pop(out)) output_.insert(output_.end(), stacked_.begin(), stacked_.end());
    } else {
      first = static_cast<double>(mfcc_->first_ready_frame());
      const size_t n = mfcc_->frames_ready();
      for (size_t i = 0; i < n; ++i) {
        const auto f = mfcc_->frame(i);
        output_.insert(output_.end(), f.data(), f.data() + D);
      }
      mfcc_->pop_frames(n);
    }
    val out = val::object();
    out.set("firstFrame", first);
    out.set("count", static_cast<double>(output_.size() / D));
    out.set("dim", D);
    out.set("data", val::global("Float64Array")
                        .new_(val(emscripten::typed_memory_view(output_.size(), output_.data()))));
    return out;
  }

  val info() const {
    const MfccFraming& f = mfcc_->framing();
    val out = val::object();
    out.set("sampleRateHz", options_.sample_rate_hz);
    out.set("frameRateHz", options_.frame_rate_hz);
    out.set("hopSamples", f.hop_samples);
    out.set("windowLength", f.window_length);
    out.set("fftLength", f.fft_length);
    out.set("numCoefficients", mfcc_->num_coefficients());
    out.set("context", context_ ? context_->context().past : 0);
    out.set("dim", dim());
    out.set("samplesAccepted", static_cast<double>(mfcc_->samples_accepted()));
    return out;
  }

 private:
  Status move_to_context() {
    if (!context_) return Status::Ok();
    while (mfcc_->pop_frame(frame_)) AVHMM_RETURN_IF_ERROR(context_->push(frame_));
    return Status::Ok();
  }

  std::string error_;
  MfccOptions options_;
  std::optional<MfccStream> mfcc_;
  std::optional<ContextStream> context_;
  std::vector<float> input_;
  std::vector<double> output_;
  Eigen::VectorXd frame_, stacked_;
};

// Offline MFCC of a whole Float32Array: {count, dim, data: Float64Array [count·dim]}.
val compute_mfcc_js(const val& samples, const val& options) {
  Result<ParsedOptions> parsed = parse_options(options);
  if (!parsed.ok()) return error_to_js(parsed.status());
  if (parsed->context != 0) return error_to_js(Status::Error("computeMfcc: no context here; stack with a front end"));
  const std::vector<float> x = emscripten::convertJSArrayToNumberVector<float>(samples);
  Result<Eigen::MatrixXd> c = compute_mfcc(x.data(), x.size(), parsed->mfcc);
  if (!c.ok()) return error_to_js(c.status());
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = *c;
  val out = val::object();
  out.set("count", static_cast<double>(rows.rows()));
  out.set("dim", static_cast<int>(rows.cols()));
  out.set("data", val::global("Float64Array")
                      .new_(val(emscripten::typed_memory_view(static_cast<size_t>(rows.size()), rows.data()))));
  return value_to_js(out);
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_frontend) {
  using avhmm::wasm::FrontEnd;
  emscripten::class_<FrontEnd>("FrontEnd")
      .constructor<const emscripten::val&>()
      .function("error", &FrontEnd::error)
      .function("dim", &FrontEnd::dim)
      .function("inputView", &FrontEnd::input_view)
      .function("accept", &FrontEnd::accept)
      .function("finish", &FrontEnd::finish)
      .function("reset", &FrontEnd::reset)
      .function("takeFrames", &FrontEnd::take_frames)
      .function("framesReady", &FrontEnd::frames_ready)
      .function("info", &FrontEnd::info);
  emscripten::function("computeMfcc", &avhmm::wasm::compute_mfcc_js);
  // The front end's field table (MfccOptions::Fields): what createFrontEnd reads, the model
  // file stores and `avhmm mfcc` has flags for.
  emscripten::function("mfccFields", &avhmm::wasm::option_fields_to_js<avhmm::MfccOptions>);
}
