// Bindings of the face-mesh marks (core/avhmm/training/face_mesh_marks.h, ibug68_layout.h,
// frame_resampling.h, take_corpus.h): a page that tracks the webcam with the MediaPipe face
// mesh turns its vertices into the marks `avhmm corpus import video --landmarks mesh` writes,
// puts them on a constant frame-rate grid and hands the layout to trainModel; takeToCorpus
// does all of it for a take of the training panel, as `avhmm corpus import session` does. Arrays cross as typed
// arrays, row-major, one frame per row; failures come back as {ok: false, message} naming
// the argument, which the ES wrapper (avhmm.mjs) throws.
#include <emscripten/bind.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/training/face_mesh_marks.h"
#include "avhmm/training/frame_resampling.h"
#include "avhmm/training/ibug68_layout.h"
#include "avhmm/training/take_corpus.h"
#include "js_fields.h"
#include "result_to_js.h"

namespace avhmm::wasm {
namespace {

using emscripten::val;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A Float32Array or Float64Array (or, for `times`, an array of numbers) as doubles: one
// copy into wasm memory (TypedArray.set), not a JS call per element.
Status copy_numbers(const val& v, const std::string& where, bool plain_array_ok, std::vector<double>* out) {
  if (v.instanceof(val::global("Float64Array"))) {
    out->resize(v["length"].as<size_t>());
    val(emscripten::typed_memory_view(out->size(), out->data())).call<void>("set", v);
    return Status::Ok();
  }
  if (v.instanceof(val::global("Float32Array"))) {
    std::vector<float> f(v["length"].as<size_t>());
    val(emscripten::typed_memory_view(f.size(), f.data())).call<void>("set", v);
    out->assign(f.begin(), f.end());
    return Status::Ok();
  }
  if (plain_array_ok && v.isArray()) {
    *out = emscripten::convertJSArrayToNumberVector<double>(v);
    return Status::Ok();
  }
  return Status::Error(where + (plain_array_ok ? " must be an array of numbers or a Float64Array"
                                               : " must be a Float32Array or Float64Array"));
}

// [rows, cols] → a new Float64Array, row-major (copied out of the heap, which may move).
val to_float64_array(const Eigen::MatrixXd& m) {
  std::vector<double> flat(static_cast<size_t>(m.size()));
  Eigen::Map<RowMajor>(flat.data(), m.rows(), m.cols()) = m;
  return val::global("Float64Array").new_(val(emscripten::typed_memory_view(flat.size(), flat.data())));
}

val neutral_to_js(const NeutralSpec& spec) {
  val out = val::object();
  switch (spec.method) {
    case NeutralMethod::kUtteranceFrames:
      out.set("method", std::string("utterance_frames"));
      break;
    case NeutralMethod::kFirstLast:
      out.set("method", std::string("first_last"));
      out.set("count", spec.count);
      break;
    case NeutralMethod::kFrame:
      out.set("method", std::string("frame"));
      out.set("utterance", spec.utterance);
      out.set("frame", spec.frame);
      break;
  }
  return out;
}

val face_mesh_layout_js(double frame_rate_hz) {
  if (!(std::isfinite(frame_rate_hz) && frame_rate_hz > 0))
    return error_to_js(Status::Error("faceMeshLayout: frameRateHz must be a positive number"));
  const CorpusLayout layout = ibug68_layout(frame_rate_hz);
  val out = val::object();
  out.set("frameRateHz", layout.frame_rate_hz);
  val names = val::array(), references = val::array(), points = val::object();
  for (const std::string& n : layout.marks.names) names.call<void>("push", n);
  for (const std::string& r : layout.reference_marks) references.call<void>("push", r);
  for (const auto& [mark, point] : layout.feature_points) points.set(mark, point);
  out.set("markNames", names);
  out.set("markDim", layout.marks.dim);
  out.set("units", layout.units);
  out.set("referenceMarks", references);
  out.set("headMotion", std::string(head_motion_name(layout.head_motion)));
  out.set("featurePoints", points);
  out.set("neutral", neutral_to_js(layout.neutral));
  return value_to_js(out);
}

val face_mesh_to_marks_js(const val& vertices_js, int frames) {
  std::vector<double> v;
  if (Status s = copy_numbers(vertices_js, "faceMeshToMarks: vertices", false, &v); !s.ok()) return error_to_js(s);
  const long width = 3L * kFaceMeshVertices;
  if (frames < 0 || static_cast<long>(v.size()) != frames * width)
    return error_to_js(Status::Error("faceMeshToMarks: vertices has " + std::to_string(v.size()) +
                                     " values, expected frames · 468 · 3 = " + std::to_string(frames) + " · " +
                                     std::to_string(width)));
  auto faces = face_mesh_to_marks(Eigen::Map<const RowMajor>(v.data(), frames, width));
  if (!faces.ok()) return error_to_js(faces.status());
  return value_to_js(to_float64_array(*faces));
}

val resample_tracked_frames_js(const val& times_js, const val& faces_js, double frame_rate_hz, double max_gap_s,
                               int frames) {
  std::vector<double> times, faces;
  if (Status s = copy_numbers(times_js, "resampleTrackedFrames: times", true, &times); !s.ok()) return error_to_js(s);
  if (Status s = copy_numbers(faces_js, "resampleTrackedFrames: faces", false, &faces); !s.ok()) return error_to_js(s);
  if (times.empty()) return error_to_js(Status::Error("resampleTrackedFrames: times is empty, expected one time per tracked frame"));
  if (faces.size() % times.size() != 0 || faces.empty())
    return error_to_js(Status::Error("resampleTrackedFrames: faces has " + std::to_string(faces.size()) +
                                     " values, not a positive multiple of the " + std::to_string(times.size()) + " times"));
  const long rows = static_cast<long>(times.size()), width = static_cast<long>(faces.size()) / rows;
  auto out = resample_tracked_frames(times, Eigen::Map<const RowMajor>(faces.data(), rows, width), frame_rate_hz, max_gap_s,
                                     frames);
  if (!out.ok()) return error_to_js(out.status());
  return value_to_js(to_float64_array(*out));
}

val face_mesh_neutral_frames_js(const val& faces_js, int frames, int count) {
  std::vector<double> faces;
  if (Status s = copy_numbers(faces_js, "faceMeshNeutralFrames: faces", false, &faces); !s.ok()) return error_to_js(s);
  if (frames < 1 || faces.size() % frames != 0)
    return error_to_js(Status::Error("faceMeshNeutralFrames: faces has " + std::to_string(faces.size()) +
                                     " values, not a multiple of frames " + std::to_string(frames)));
  if (count < 1) return error_to_js(Status::Error("faceMeshNeutralFrames: count must be at least 1"));
  const auto width = static_cast<Eigen::Index>(faces.size() / frames);
  const Eigen::Map<const RowMajor> rows(faces.data(), frames, width);
  val out = val::array();
  for (int f : neutral_frames_with_face(rows, count)) out.call<void>("push", f);
  return value_to_js(out);
}

// The take options (TakeOptions' field table, in camelCase), the defaults of TakeOptions
// where absent; an unknown key is an error. validate() checks the ranges.
Result<TakeOptions> parse_take_options(const val& js) {
  TakeOptions o;
  AVHMM_RETURN_IF_ERROR(JsFields::expect_object(js, "takeToCorpus: options"));
  const JsFields f(js, "takeToCorpus: option ");
  AVHMM_RETURN_IF_ERROR(f.only(js_option_keys<TakeOptions>()));
  AVHMM_RETURN_IF_ERROR(read_option_fields(f, o));
  return o;
}

val take_options_js(const val& options_js) {
  auto options = parse_take_options(options_js);
  if (!options.ok()) return error_to_js(options.status());
  if (Status s = validate(*options); !s.ok()) return error_to_js(s);
  return value_to_js(option_values_to_js(*options));
}

Result<Take> parse_take(const val& js) {
  if (js.typeOf().as<std::string>() != "object" || js.isNull())
    return Status::Error("takeToCorpus: take must be an object {sampleRateHz, audioStartFrame, samples, frameTimes, vertices, sentences}");
  Take take;
  const std::string where = "takeToCorpus: take.";
  const JsFields f(js, where);
  AVHMM_RETURN_IF_ERROR(f.number("sampleRateHz", &take.sample_rate_hz));
  double start = 0;
  AVHMM_RETURN_IF_ERROR(f.number("audioStartFrame", &start));
  if (start != std::floor(start) || std::abs(start) > 9007199254740992.0)
    return Status::Error(where + "audioStartFrame must be an integer (the clock's sample frame of samples[0])");
  take.audio_start_frame = static_cast<std::int64_t>(start);
  const val samples = js["samples"];
  if (!samples.instanceof(val::global("Float32Array"))) return Status::Error(where + "samples must be a Float32Array");
  take.samples.resize(samples["length"].as<size_t>());
  val(emscripten::typed_memory_view(take.samples.size(), take.samples.data())).call<void>("set", samples);
  AVHMM_RETURN_IF_ERROR(copy_numbers(js["frameTimes"], where + "frameTimes", true, &take.frame_times_s));
  const val vertices = js["vertices"];
  if (!vertices.instanceof(val::global("Float32Array")))
    return Status::Error(where + "vertices must be a Float32Array [frames · 468 · 3] (NaN for a frame without a face)");
  const size_t frames = take.frame_times_s.size(), width = 3 * kFaceMeshVertices;
  if (vertices["length"].as<size_t>() != frames * width)
    return Status::Error(where + "vertices has " + std::to_string(vertices["length"].as<size_t>()) +
                         " values, expected frameTimes.length · 468 · 3 = " + std::to_string(frames) + " · " + std::to_string(width));
  {
    std::vector<float> v(frames * width);
    val(emscripten::typed_memory_view(v.size(), v.data())).call<void>("set", vertices);
    auto marks = face_mesh_to_marks(v.data(), static_cast<Eigen::Index>(frames));
    if (!marks.ok()) return Status::Error(where + "vertices: " + marks.message());
    take.marks = std::move(marks).value();
  }
  const val sentences = js["sentences"];
  if (!sentences.isArray()) return Status::Error(where + "sentences must be an array of {id, text, start, end}");
  const size_t n = sentences["length"].as<size_t>();
  for (size_t i = 0; i < n; ++i) {
    const val s = sentences[i];
    const std::string at = where + "sentences[" + std::to_string(i) + "].";
    if (s.typeOf().as<std::string>() != "object" || s.isNull()) return Status::Error(where + "sentences[" + std::to_string(i) + "] must be an object");
    TakeSentence sentence;
    if (!s["id"].isString()) return Status::Error(at + "id must be a string");
    sentence.id = s["id"].as<std::string>();
    if (s["text"].isString()) sentence.text = s["text"].as<std::string>();
    if (!s["start"].isNumber() || !s["end"].isNumber())
      return Status::Error(at + "start and end must be numbers (seconds on the take's clock; a sentence still being recorded has no end)");
    sentence.start_s = s["start"].as<double>();
    sentence.end_s = s["end"].as<double>();
    // The same presses on the wall clock (performance.now(), s): optional, both or neither.
    const val wall_start = s["wallStart"], wall_end = s["wallEnd"];
    if (!wall_start.isUndefined() || !wall_end.isUndefined()) {
      if (!wall_start.isNumber() || !wall_end.isNumber())
        return Status::Error(at + "wallStart and wallEnd must both be numbers (seconds on the wall clock) or both absent");
      sentence.wall_start_s = wall_start.as<double>();
      sentence.wall_end_s = wall_end.as<double>();
    }
    take.sentences.push_back(std::move(sentence));
  }
  return take;
}

val take_to_corpus_js(const val& take_js, const val& options_js) {
  auto options = parse_take_options(options_js);
  if (!options.ok()) return error_to_js(options.status());
  auto take = parse_take(take_js);
  if (!take.ok()) return error_to_js(take.status());
  auto corpus = take_to_corpus(*take, *options);
  if (!corpus.ok()) return error_to_js(corpus.status());
  val utterances = val::array();
  for (size_t i = 0; i < corpus->corpus.utterances.size(); ++i) {
    const TrainingUtterance& u = corpus->corpus.utterances[i];
    val out = val::object();
    out.set("id", u.id);
    out.set("text", corpus->texts[i]);
    out.set("sampleRateHz", u.sample_rate_hz);
    out.set("samples", val::global("Float32Array").new_(val(emscripten::typed_memory_view(u.samples.size(), u.samples.data()))));
    out.set("faces", to_float64_array(u.faces));
    out.set("frames", static_cast<int>(u.faces.rows()));
    val neutral = val::array();
    for (int f : u.neutral_frames) neutral.call<void>("push", f);
    out.set("neutralFrames", neutral);
    out.set("faceFraction", corpus->face_fractions[i]);
    utterances.call<void>("push", out);
  }
  val left = val::array();
  for (const std::string& id : corpus->left) left.call<void>("push", id);
  val out = val::object();
  val layout = face_mesh_layout_js(options->frame_rate_hz)["value"];
  out.set("layout", layout);
  out.set("utterances", utterances);
  out.set("left", left);
  out.set("seconds", corpus->seconds);
  out.set("heldOut", corpus->held_out);
  out.set("enough", corpus->enough);
  out.set("clockDrift", std::isnan(corpus->clock_drift) ? val::null() : val(corpus->clock_drift));
  out.set("inSync", corpus->in_sync);
  out.set("clockCorrected", corpus->clock_corrected);
  out.set("clockPieces", corpus->clock_pieces);
  out.set("clockShiftS", corpus->clock_shift_s);
  out.set("options", option_values_to_js(*options));
  return value_to_js(out);
}

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_face_mesh) {
  emscripten::function("faceMeshLayout", &avhmm::wasm::face_mesh_layout_js);
  emscripten::function("faceMeshToMarks", &avhmm::wasm::face_mesh_to_marks_js);
  emscripten::function("resampleTrackedFrames", &avhmm::wasm::resample_tracked_frames_js);
  emscripten::function("faceMeshNeutralFrames", &avhmm::wasm::face_mesh_neutral_frames_js);
  emscripten::function("takeToCorpus", &avhmm::wasm::take_to_corpus_js);
  emscripten::function("takeOptions", &avhmm::wasm::take_options_js);
}
