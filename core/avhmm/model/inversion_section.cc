// The "inversion" section (optional): how the model is meant to be inverted, chosen with it
// by measurement — the streaming lag L, history H and EM iterations, and the smoothing of the
// estimated track. Absent in models that leave all of it to the defaults, so files written
// before it existed read and write as they were.
#include <string>

#include "avhmm/common/json_fields.h"
#include "avhmm/inversion/visual_smoothing.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {
constexpr char kSection[] = "inversion";
}  // namespace

bool has_inversion(const InversionDefaults& d) {
  return d.lag_frames || d.history_frames || d.iterations || d.smoothing_sigma_frames > 0;
}

Json write_inversion(const InversionDefaults& d) {
  Json s = Json::object();
  if (d.lag_frames) s["lag_frames"] = *d.lag_frames;
  if (d.history_frames) s["history_frames"] = *d.history_frames;
  if (d.iterations) s["iterations"] = *d.iterations;
  if (d.smoothing_sigma_frames > 0) s["smoothing_sigma_frames"] = d.smoothing_sigma_frames;
  return s;
}

Result<InversionDefaults> read_inversion(const Json& section) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  InversionDefaults d;
  const auto optional_int = [&](const char* key, std::int64_t lo, std::int64_t hi, std::optional<int>& out) -> Status {
    if (!section.contains(key)) return Status::Ok();
    Result<std::int64_t> v = model_json::read_int(section, kSection, key, lo, hi);
    if (!v.ok()) return v.status();
    out = static_cast<int>(*v);
    return Status::Ok();
  };
  AVHMM_RETURN_IF_ERROR(optional_int("lag_frames", 0, kMaxModelLagFrames, d.lag_frames));
  AVHMM_RETURN_IF_ERROR(optional_int("history_frames", 0, kMaxModelLagFrames, d.history_frames));
  AVHMM_RETURN_IF_ERROR(optional_int("iterations", 1, 1000, d.iterations));
  if (section.contains("smoothing_sigma_frames")) {
    Result<double> sigma = model_json::read_number(section, kSection, "smoothing_sigma_frames");
    if (!sigma.ok()) return sigma.status();
    d.smoothing_sigma_frames = *sigma;
  }
  return d;
}

Status validate_inversion(const InversionDefaults& d) {
  const auto in_range = [](const char* key, const std::optional<int>& v, int lo, int hi) {
    if (!v || (*v >= lo && *v <= hi)) return Status::Ok();
    return Status::Error(std::string("inversion.") + key + " is " + std::to_string(*v) + ", expected " +
                         std::to_string(lo) + " .. " + std::to_string(hi));
  };
  AVHMM_RETURN_IF_ERROR(in_range("lag_frames", d.lag_frames, 0, kMaxModelLagFrames));
  AVHMM_RETURN_IF_ERROR(in_range("history_frames", d.history_frames, 0, kMaxModelLagFrames));
  AVHMM_RETURN_IF_ERROR(in_range("iterations", d.iterations, 1, 1000));
  if (const Status s = validate_smoothing_sigma(d.smoothing_sigma_frames); !s.ok())
    return Status::Error("inversion.smoothing_sigma_frames: " + s.message());
  return Status::Ok();
}

}  // namespace avhmm::model_sections
