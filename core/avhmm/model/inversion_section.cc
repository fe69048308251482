// The "inversion" section (optional): how the model is meant to be inverted live, chosen
// with it by measurement — today the streaming lag L. Absent in models that leave it to the
// engine's default, so files written before it existed read and write as they were.
#include <string>

#include "avhmm/inversion/visual_smoothing.h"
#include "avhmm/model/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {
constexpr char kSection[] = "inversion";
}  // namespace

bool has_inversion(const InversionDefaults& d) { return d.lag_frames.has_value() || d.smoothing_sigma_frames > 0; }

Json write_inversion(const InversionDefaults& d) {
  Json s = Json::object();
  if (d.lag_frames) s["lag_frames"] = *d.lag_frames;
  if (d.smoothing_sigma_frames > 0) s["smoothing_sigma_frames"] = d.smoothing_sigma_frames;
  return s;
}

Result<InversionDefaults> read_inversion(const Json& section) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  InversionDefaults d;
  if (section.contains("lag_frames")) {
    Result<std::int64_t> lag = model_json::read_int(section, kSection, "lag_frames", 0, kMaxModelLagFrames);
    if (!lag.ok()) return lag.status();
    d.lag_frames = static_cast<int>(*lag);
  }
  if (section.contains("smoothing_sigma_frames")) {
    Result<double> sigma = model_json::read_number(section, kSection, "smoothing_sigma_frames");
    if (!sigma.ok()) return sigma.status();
    d.smoothing_sigma_frames = *sigma;
  }
  return d;
}

Status validate_inversion(const InversionDefaults& d) {
  if (d.lag_frames && (*d.lag_frames < 0 || *d.lag_frames > kMaxModelLagFrames))
    return Status::Error("inversion.lag_frames is " + std::to_string(*d.lag_frames) + ", expected 0 .. " +
                         std::to_string(kMaxModelLagFrames));
  if (const Status s = validate_smoothing_sigma(d.smoothing_sigma_frames); !s.ok())
    return Status::Error("inversion.smoothing_sigma_frames: " + s.message());
  return Status::Ok();
}

}  // namespace avhmm::model_sections
