// Marks → FAPs (eq. 1 of fap_compute.h) and back, and whole tracks → .fap streams.
#include "avhmm/fap/fap_compute.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace avhmm {
namespace {

using Vec3 = std::array<double, 3>;

// Displacement of mapped point `row` from the neutral face, MPEG-4 frame (0 on absent axes).
Vec3 displacement(const FapMapping& mapping, const Eigen::Ref<const Eigen::VectorXd>& marks, int row) {
  Vec3 d = {0, 0, 0};
  const int mark = mapping.points[row].mark_index;
  for (int a = 0; a < 3; ++a) {
    if (!mapping.axes.has(a)) continue;
    d[a] = mapping.axes.sign[a] * marks(mapping.axes.source[a] * mapping.num_marks() + mark) - mapping.neutral(row, a);
  }
  return d;
}

// The jaw's displacement along `axis` as FAPs of the chin (2.1) describe it, for the
// jaw-relative FAPs; 0 when the chin is not mapped.
double jaw_displacement(const FapMapping& mapping, const FapValues& faps, int axis) {
  double d = 0;
  for (int id : mapping.faps) {
    const FapInfo& fap = *find_fap(id);
    if (fap.axis != axis || std::string(fap.feature_point) != "2.1" || !faps.has(id)) continue;
    d += fap.sign * faps.get(id) * mapping.fapu.unit(fap.unit);
  }
  return d;
}

}  // namespace

Result<FapValues> compute_faps(const FapMapping& mapping, const Eigen::Ref<const Eigen::VectorXd>& marks) {
  if (marks.size() != mapping.face_size()) {
    return Status::Error("compute_faps: a frame has " + std::to_string(marks.size()) + " values, the mapping expects " +
                         std::to_string(mapping.face_size()) + " (" + std::to_string(mapping.num_marks()) + " marks × " +
                         std::to_string(mapping.dim) + ")");
  }
  const int chin = mapping.find_point("2.1");
  const Vec3 chin_d = chin >= 0 ? displacement(mapping, marks, chin) : Vec3{0, 0, 0};
  FapValues values;
  for (int id : mapping.faps) {
    const FapInfo& fap = *find_fap(id);
    const int row = mapping.find_point(fap.feature_point);
    const Vec3 d = displacement(mapping, marks, row);
    double along = d[fap.axis];
    if (fap.jaw_relative) along -= chin_d[fap.axis];
    if (!std::isfinite(along)) {
      return Status::Error("compute_faps: mark \"" + mapping.points[row].mark + "\" (FP " + fap.feature_point + ") is not finite");
    }
    values.set(id, fap.sign * along / mapping.fapu.unit(fap.unit));
  }
  return values;
}

Eigen::VectorXd apply_faps(const FapMapping& mapping, const FapValues& faps, const Eigen::Ref<const Eigen::VectorXd>& neutral_face) {
  assert(neutral_face.size() == mapping.face_size());
  Eigen::VectorXd face = neutral_face;
  const Vec3 jaw = {jaw_displacement(mapping, faps, 0), jaw_displacement(mapping, faps, 1), jaw_displacement(mapping, faps, 2)};
  for (int id : mapping.faps) {
    if (!faps.has(id)) continue;
    const FapInfo& fap = *find_fap(id);
    const int row = mapping.find_point(fap.feature_point);
    double along = fap.sign * faps.get(id) * mapping.fapu.unit(fap.unit);
    if (fap.jaw_relative) along += jaw[fap.axis];
    const int a = fap.axis;
    face(mapping.axes.source[a] * mapping.num_marks() + mapping.points[row].mark_index) += mapping.axes.sign[a] * along;
  }
  return face;
}

Result<FapStream> marks_to_fap_stream(const FapMapping& mapping, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                      double frame_rate_hz, const std::string& name,
                                      const FapQuantizeOptions& options, FapQuantizeReport* report) {
  AVHMM_RETURN_IF_ERROR(validate_fap_mapping(mapping));
  if (faces.cols() != mapping.face_size()) {
    return Status::Error("marks_to_fap: the marks have " + std::to_string(faces.cols()) + " columns, the mapping expects " +
                         std::to_string(mapping.face_size()));
  }
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz)) return Status::Error("marks_to_fap: frame rate must be positive");
  FapStream stream;
  stream.name = name;
  stream.frame_rate_hz = frame_rate_hz;
  FapQuantizeReport counts;
  for (Eigen::Index t = 0; t < faces.rows(); ++t) {
    FapFrame frame;
    frame.number = static_cast<int>(t);
    ++counts.frames;
    Result<FapValues> values = compute_faps(mapping, faces.row(t).transpose());
    if (!values.ok()) {  // a missing frame: nothing to say about it
      ++counts.missing_frames;
      stream.frames.push_back(frame);
      continue;
    }
    // Jaw FAPs first: when one is clamped, the jaw-relative FAPs on its axis are re-measured
    // from the clamped jaw, so a player lands the lower lip where the marks put it.
    FapValues adjusted = *values;
    for (int pass = 0; pass < 2; ++pass) {
      for (int id : mapping.faps) {
        const FapInfo& fap = *find_fap(id);
        const bool is_jaw = std::string(fap.feature_point) == "2.1";
        if (is_jaw != (pass == 0)) continue;
        double v = std::round(adjusted.get(id));
        const double lo = fap.min_value, hi = fap.max_value;
        if (!fap.bidirectional && v < 0) {
          if (!options.clamp_unidirectional) {
            return Status::Error(std::string("marks_to_fap: frame ") + std::to_string(t) + ": " + fap.name + " = " +
                                 std::to_string(static_cast<long>(v)) + " is negative but the FAP is unidirectional");
          }
          ++counts.clamped_values;
          v = 0;
        }
        if (v < lo || v > hi) {
          if (!options.clamp_to_range) {
            return Status::Error(std::string("marks_to_fap: frame ") + std::to_string(t) + ": " + fap.name + " = " +
                                 std::to_string(static_cast<long>(v)) + " is outside the standard's range [" +
                                 std::to_string(fap.min_value) + ", " + std::to_string(fap.max_value) + "]");
          }
          ++counts.clamped_values;
          v = std::clamp(v, lo, hi);
        }
        frame.present[id - 1] = true;
        frame.value[id - 1] = static_cast<int>(v);
        if (!is_jaw) continue;
        // v_k += sign_k · sign_j · (v_j − v_j') · unit_j / unit_k for jaw-relative k on j's axis.
        const double clamped_by = std::round(values->get(id)) - v;
        if (clamped_by == 0) continue;
        const double change = clamped_by * mapping.fapu.unit(fap.unit);
        for (int other : mapping.faps) {
          const FapInfo& rel = *find_fap(other);
          if (!rel.jaw_relative || rel.axis != fap.axis) continue;
          adjusted.set(other, adjusted.get(other) + rel.sign * fap.sign * change / mapping.fapu.unit(rel.unit));
        }
      }
    }
    stream.frames.push_back(frame);
  }
  if (report) *report = counts;
  return stream;
}

Result<std::string> marks_to_fap_text(const FapMapping& mapping, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                      double frame_rate_hz, const std::string& name,
                                      const FapQuantizeOptions& options, FapQuantizeReport* report) {
  Result<FapStream> stream = marks_to_fap_stream(mapping, faces, frame_rate_hz, name, options, report);
  if (!stream.ok()) return stream.status();
  return format_fap_text(*stream);
}

}  // namespace avhmm
