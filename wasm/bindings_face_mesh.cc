// Bindings of the face-mesh marks (core/avhmm/training/face_mesh_marks.h, ibug68_layout.h,
// frame_resampling.h): a page that tracks the webcam with the MediaPipe face mesh turns its
// vertices into the marks `avhmm corpus import video --landmarks mesh` writes, puts them on
// a constant frame-rate grid and hands the layout to trainModel. Arrays cross as typed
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

}  // namespace
}  // namespace avhmm::wasm

EMSCRIPTEN_BINDINGS(avhmm_face_mesh) {
  emscripten::function("faceMeshLayout", &avhmm::wasm::face_mesh_layout_js);
  emscripten::function("faceMeshToMarks", &avhmm::wasm::face_mesh_to_marks_js);
  emscripten::function("resampleTrackedFrames", &avhmm::wasm::resample_tracked_frames_js);
  emscripten::function("faceMeshNeutralFrames", &avhmm::wasm::face_mesh_neutral_frames_js);
}
