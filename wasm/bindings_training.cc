// Bindings of training (core/avhmm/training/train_corpus.h): `avhmm train` from JS, on an
// in-memory corpus, with the CLI's options in camelCase and its defaults, a progress
// callback that can cancel, and the model returned in its file form {json, blob}, which
// loadModel parses into the handle the engine takes. The ES wrapper (avhmm.mjs, trainModel)
// documents the shapes; lipOpeningScore scores a model on held-out utterances of such a
// corpus (the measure of `avhmm eval --opening`). Every failure comes back as {ok: false, message} naming the
// utterance or option.
#include <emscripten/bind.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/evaluation/lip_opening_score.h"
#include "avhmm/frontend/context.h"
#include "avhmm/model/model.h"
#include "avhmm/training/train_corpus.h"
#include "avhmm/training/training_data.h"
#include "js_fields.h"
#include "model_handle.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;

// One copy of a typed array into wasm memory (TypedArray.set), not a JS call per element.
template <class T>
Status copy_typed_array(const val& v, const char* type, const std::string& where, std::vector<T>* out) {
  if (!v.instanceof(val::global(type))) return Status::Error(where + " must be a " + type);
  out->resize(v["length"].as<size_t>());
  val(emscripten::typed_memory_view(out->size(), out->data())).call<void>("set", v);
  return Status::Ok();
}

Result<HeadMotion> parse_head_motion(const std::string& name, const std::string& where) {
  if (name == "none") return HeadMotion::kNone;
  if (name == "translation") return HeadMotion::kTranslation;
  if (name == "rigid") return HeadMotion::kRigid;
  if (name == "similarity") return HeadMotion::kSimilarity;
  return Status::Error(where + " is \"" + name + "\", expected none, translation, rigid or similarity");
}

Result<NeutralSpec> parse_neutral(const val& js) {
  NeutralSpec spec;
  if (js.isUndefined() || js.isNull()) return spec;
  if (js_type_of(js) != "object") return Status::Error("corpus.layout.neutral must be an object");
  const JsFields f(js, "corpus.layout.neutral.");
  std::string method = "first_last";
  AVHMM_RETURN_IF_ERROR(f.string("method", &method));
  if (method == "first_last") {
    spec.method = NeutralMethod::kFirstLast;
    AVHMM_RETURN_IF_ERROR(f.integer("count", &spec.count));
  } else if (method == "utterance_frames") {
    spec.method = NeutralMethod::kUtteranceFrames;
  } else if (method == "frame") {
    spec.method = NeutralMethod::kFrame;
    AVHMM_RETURN_IF_ERROR(f.string("utterance", &spec.utterance));
    AVHMM_RETURN_IF_ERROR(f.integer("frame", &spec.frame));
  } else {
    return Status::Error("corpus.layout.neutral.method is \"" + method +
                         "\", expected first_last, utterance_frames or frame");
  }
  return spec;
}

Result<CorpusLayout> parse_layout(const val& js) {
  if (js_type_of(js) != "object" || js.isNull()) return Status::Error("corpus.layout must be an object");
  CorpusLayout layout;
  const JsFields f(js, "corpus.layout.");
  AVHMM_RETURN_IF_ERROR(f.number("frameRateHz", &layout.frame_rate_hz));
  AVHMM_RETURN_IF_ERROR(f.strings("markNames", &layout.marks.names));
  AVHMM_RETURN_IF_ERROR(f.integer("markDim", &layout.marks.dim));
  AVHMM_RETURN_IF_ERROR(f.string("units", &layout.units));
  AVHMM_RETURN_IF_ERROR(f.strings("referenceMarks", &layout.reference_marks));
  std::string motion = "none";
  AVHMM_RETURN_IF_ERROR(f.string("headMotion", &motion));
  auto parsed = parse_head_motion(motion, "corpus.layout.headMotion");
  if (!parsed.ok()) return parsed.status();
  layout.head_motion = *parsed;
  auto neutral = parse_neutral(js["neutral"]);
  if (!neutral.ok()) return neutral.status();
  layout.neutral = *neutral;
  if (f.has("featurePoints")) {
    const val points = js["featurePoints"];
    if (js_type_of(points) != "object") return Status::Error("corpus.layout.featurePoints must be an object {mark: \"8.3\"}");
    for (const std::string& mark : js_keys_of(points)) {
      if (!points[mark].isString())
        return Status::Error("corpus.layout.featurePoints." + mark + " must be a string such as \"8.3\"");
      layout.feature_points[mark] = points[mark].as<std::string>();
    }
  }
  return layout;
}

Result<TrainingUtterance> parse_utterance(const val& js, size_t index, const CorpusLayout& layout) {
  const std::string at = "corpus.utterances[" + std::to_string(index) + "]";
  if (js_type_of(js) != "object" || js.isNull()) return Status::Error(at + " must be an object");
  TrainingUtterance u;
  AVHMM_RETURN_IF_ERROR(JsFields(js, at + ".").string("id", &u.id));
  if (u.id.empty()) return Status::Error(at + ".id must be a non-empty string");
  const std::string where = "utterance " + u.id + ": ";
  const JsFields f(js, where);
  AVHMM_RETURN_IF_ERROR(f.number("sampleRateHz", &u.sample_rate_hz));
  if (!f.has("samples")) return Status::Error(where + "samples is missing (a Float32Array)");
  AVHMM_RETURN_IF_ERROR(copy_typed_array(js["samples"], "Float32Array", where + "samples", &u.samples));
  if (!f.has("faces")) return Status::Error(where + "faces is missing (a Float64Array [frames · P·dim])");
  std::vector<double> faces;
  AVHMM_RETURN_IF_ERROR(copy_typed_array(js["faces"], "Float64Array", where + "faces", &faces));
  // Rows from `frames` when given (then a wrong width is reported as such), else from P·dim.
  const long size = static_cast<long>(faces.size());
  long width = layout.marks.face_size();
  int frames = 0;
  AVHMM_RETURN_IF_ERROR(f.integer("frames", &frames));
  if (f.has("frames")) {
    if (frames < 1 || size % frames != 0)
      return Status::Error(where + "faces has " + std::to_string(size) + " values, not a multiple of frames " +
                           std::to_string(frames));
    width = size / frames;
  } else if (width < 1 || size % width != 0) {
    return Status::Error(where + "faces has " + std::to_string(size) + " values, not a multiple of P·dim = " +
                         std::to_string(width));
  }
  const long rows = width > 0 ? size / width : 0;
  u.faces = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(faces.data(), rows, width);
  std::vector<double> neutral_frames;
  AVHMM_RETURN_IF_ERROR(f.numbers("neutralFrames", &neutral_frames));
  for (double n : neutral_frames) {
    if (n != std::floor(n) || std::abs(n) > 1e9) return Status::Error(where + "neutralFrames must hold frame numbers");
    u.neutral_frames.push_back(static_cast<int>(n));
  }
  return u;
}

Result<TrainingCorpus> parse_corpus(const val& js) {
  if (js_type_of(js) != "object" || js.isNull()) return Status::Error("corpus must be an object {name, layout, utterances}");
  TrainingCorpus corpus;
  corpus.name = "corpus";
  AVHMM_RETURN_IF_ERROR(JsFields(js, "corpus.").string("name", &corpus.name));
  auto layout = parse_layout(js["layout"]);
  if (!layout.ok()) return layout.status();
  corpus.layout = *layout;
  const val utterances = js["utterances"];
  if (!utterances.isArray()) return Status::Error("corpus.utterances must be an array");
  const size_t n = utterances["length"].as<size_t>();
  for (size_t i = 0; i < n; ++i) {
    auto u = parse_utterance(utterances[i], i, corpus.layout);
    if (!u.ok()) return u.status();
    corpus.utterances.push_back(std::move(u).value());
  }
  return corpus;
}

// The front end's fields training takes (the CLI's train flags --num-ceps, --c0, --window,
// --low-freq, --high-freq), by their JS names in MfccOptions' table (as createFrontEnd's).
bool is_training_mfcc_key(const std::string& key) {
  for (const char* name : {"num_ceps", "include_c0", "window_length_s", "low_freq_hz", "high_freq_hz"})
    if (key == camel_case_field(name)) return true;
  return false;
}

// The CLI's train flags in camelCase with the core's units in the names (docs/cli.md,
// docs/js-api.md); an unknown key is an error, so that a misspelt option does not silently
// train with the default.
Result<TrainingOptions> parse_options(const val& js) {
  TrainingOptions o;
  if (js.isUndefined() || js.isNull()) return o;
  if (js_type_of(js) != "object") return Status::Error("trainModel: options must be an object");
  const JsFields f(js, "trainModel: option ");
  for (const std::string& key : js_keys_of(js)) {
    const char* k = key.c_str();
    Status s = Status::Ok();
    if (key == "states") s = f.integer(k, &o.hmm.states);
    else if (key == "mixtures") s = f.integer(k, &o.hmm.mixtures);
    else if (key == "components") s = f.integer(k, &o.components);
    else if (key == "audioDims") s = f.integer(k, &o.hmm.audio_dims);
    else if (key == "visualDeltas") s = f.integer(k, &o.hmm.visual_deltas);
    else if (is_training_mfcc_key(key)) {
      bool found = false;
      s = read_option_field(f, key, o.mfcc, &found);
    } else if (key == "frameRateHz") s = f.number(k, &o.frame_rate_hz);
    else if (key == "adaptSeconds") s = f.number(k, &o.adapt_seconds);
    else if (key == "adaptPriorSeconds") s = f.number(k, &o.adapt_prior_seconds);
    else if (key == "adaptMeanOnly") s = f.boolean(k, &o.adapt_mean_only);
    else if (key == "augmentWarp") s = f.numbers(k, &o.augment_warp);
    else if (key == "streamingLag") s = f.integer(k, &o.streaming_lag);
    else if (key == "streamingHistory") s = f.integer(k, &o.streaming_history);
    else if (key == "streamingIterations") s = f.integer(k, &o.streaming_iterations);
    else if (key == "smoothing") s = f.number(k, &o.smoothing);
    else if (key == "notice") s = f.string(k, &o.notice);
    else if (key == "date") s = f.string(k, &o.date);
    else if (key == "iterations") s = f.integer(k, &o.baum_welch.max_iterations);
    else if (key == "tolerance") s = f.number(k, &o.baum_welch.tolerance);
    else if (key == "ridge") s = f.number(k, &o.baum_welch.ridge);
    else if (key == "varianceFloor") s = f.number(k, &o.baum_welch.variance_floor);
    else if (key == "seed") s = f.unsigned_integer(k, &o.hmm.seed);
    else if (key == "covariance") {
      std::string name;
      s = f.string(k, &name);
      if (s.ok()) {
        auto c = parse_covariance(name);
        if (c.ok()) o.hmm.covariance = *c;
        else s = Status::Error("trainModel: option covariance: " + c.message());
      }
    } else if (key == "context") {
      // "5", "3:1" or a number tc.
      const val v = js[k];
      std::string text = v.isString() ? v.as<std::string>() : "";
      if (v.isNumber()) {
        const double tc = v.as<double>();
        text = tc == std::floor(tc) && std::abs(tc) < 1e6 ? std::to_string(static_cast<int>(tc)) : "not an integer";
      }
      auto c = parse_context(text);
      if (c.ok()) o.hmm.context = *c;
      else s = Status::Error("trainModel: option context: " + c.message());
    } else if (key == "kernel") {
      std::string name;
      s = f.string(k, &name);
      if (s.ok() && name == "portable") o.baum_welch.kernel = ProjectionKernel::kPortable;
      else if (s.ok() && name != "auto") s = Status::Error("trainModel: option kernel is \"" + name + "\", expected auto or portable");
    } else {
      s = Status::Error("trainModel: unknown option " + key);
    }
    AVHMM_RETURN_IF_ERROR(s);
  }
  return o;
}

val summary_to_js(const TrainingSummary& s) {
  val out = val::object();
  out.set("components", s.components);
  out.set("basisFramesUsed", s.basis_report.frames_used);
  out.set("basisFramesSkipped", s.basis_report.frames_skipped);
  out.set("icaConverged", s.basis_report.ica_converged);
  out.set("icaIterations", s.basis_report.ica_iterations);
  out.set("hasFaps", s.has_fap);
  out.set("fapNote", s.fap_note);
  out.set("iterations", static_cast<int>(s.report.iterations.size()));
  out.set("finalLogLikelihood", s.report.final_log_likelihood);
  out.set("converged", s.report.converged);
  out.set("numSequences", s.report.num_sequences);
  out.set("totalFrames", static_cast<double>(s.report.total_frames));
  val ll = val::array(), seconds = val::array();
  for (const IterationReport& r : s.report.iterations) {
    ll.call<void>("push", r.log_likelihood);
    seconds.call<void>("push", r.seconds);
  }
  out.set("logLikelihoods", ll);    // per iteration, of the model before its M-step
  out.set("iterationSeconds", seconds);  // per iteration, wall clock (E-step + M-step)
  out.set("flooredVariances", s.report.floored_variances);
  out.set("repairedCovariances", s.report.repaired_covariances);
  out.set("reseededMixtures", s.report.reseeded_mixtures);
  out.set("deadStates", s.report.dead_states);
  return out;
}

// → {ok, value: {json, blob: Uint8Array, summary}} | {ok: false, message}. `progress`:
// undefined or a function ({stage, done, total}) → false to cancel.
val train_model_js(const val& corpus_js, const val& options_js, const val& progress_js) {
  auto corpus = parse_corpus(corpus_js);
  if (!corpus.ok()) return error_to_js(corpus.status());
  auto options = parse_options(options_js);
  if (!options.ok()) return error_to_js(options.status());
  TrainingProgressFn progress;
  if (js_type_of(progress_js) == "function") {
    progress = [&progress_js](const TrainingProgress& p) {
      val event = val::object();
      event.set("stage", std::string(training_stage_name(p.stage)));
      event.set("done", p.done);
      event.set("total", p.total);
      return !progress_js(event).isFalse();
    };
  } else if (!progress_js.isUndefined() && !progress_js.isNull()) {
    return error_to_js(Status::Error("trainModel: progress must be a function"));
  }
  TrainingSummary summary;
  auto model = train_corpus(*corpus, {}, *options, progress, &summary);
  if (!model.ok()) return error_to_js(model.status());
  auto serialized = serialize_model(*model);
  if (!serialized.ok()) return error_to_js(serialized.status());
  const std::string& blob = serialized->blob;
  val out = val::object();
  out.set("json", serialized->json);
  // new Uint8Array(view) copies out of the wasm heap, which the next call may move.
  out.set("blob", val::global("Uint8Array")
                      .new_(val(emscripten::typed_memory_view(blob.size(), reinterpret_cast<const uint8_t*>(blob.data())))));
  out.set("summary", summary_to_js(summary));
  return value_to_js(out);
}

// The held-out score of a trained model on utterances with tracked marks, what `avhmm eval
// --opening` computes (score_lip_opening, evaluation/lip_opening_score.h): the corpus's
// features as the CLI loads a test corpus (the model's MFCC options and
// lip_opening_head_reference), the model's own inversion options. The marks must be at the
// model's frame rate (trainModel's frameRate default keeps the corpus's).
// → {ok, value: {meanR, scored, utterances: [{id, r, frames}]}}; an unscorable utterance (a
// still mouth) has r NaN and does not count in meanR.
val lip_opening_score_js(const ModelHandle& handle, const val& corpus_js) {
  if (!handle.ok()) return error_to_js(Status::Error("lipOpeningScore: model: " + handle.error()));
  const Model& model = handle.model();
  auto corpus = parse_corpus(corpus_js);
  if (!corpus.ok()) return error_to_js(corpus.status());
  const CorpusLayout& layout = corpus->layout;
  if (std::abs(layout.frame_rate_hz - model.mfcc.frame_rate_hz) > 1e-9)
    return error_to_js(Status::Error("lipOpeningScore: corpus.layout.frameRateHz is " + std::to_string(layout.frame_rate_hz) +
                                     ", expected the model's frame rate " + std::to_string(model.mfcc.frame_rate_hz)));
  // The marks first: a corpus without lip midpoints fails before its audio is analysed.
  auto marks = corpus_lip_opening_marks(corpus->name, layout);
  if (!marks.ok()) return error_to_js(Status::Error("lipOpeningScore: " + marks.message()));
  std::vector<int> all(corpus->utterances.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  auto features = corpus_features(*corpus, all, model.mfcc, lip_opening_head_reference(model, layout));
  if (!features.ok()) return error_to_js(Status::Error("lipOpeningScore: " + features.message()));
  auto score = score_lip_opening(model, *features, {OfflineLipSyncOptions::ForModel(model)});
  if (!score.ok()) return error_to_js(Status::Error("lipOpeningScore: " + score.message()));
  val utterances = val::array();
  for (const UtteranceLipOpening& u : score->utterances) {
    val e = val::object();
    e.set("id", u.id);
    e.set("frames", u.frames);
    e.set("r", u.r);
    utterances.call<void>("push", e);
  }
  val out = val::object();
  out.set("meanR", score->mean_r);
  out.set("scored", score->scored);
  out.set("utterances", utterances);
  return value_to_js(out);
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_training) {
  emscripten::function("trainModel", &avhmm::wasm::train_model_js);
  emscripten::function("lipOpeningScore", &avhmm::wasm::lip_opening_score_js);
}
