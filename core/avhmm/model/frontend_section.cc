// The "frontend" section: how audio becomes o_at — the co-articulation context tc (and the
// MFCC options and feature normalisation once their types are in the core).
#include "avhmm/model/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {
constexpr char kSection[] = "frontend";
// The paper uses tc in 2..5; anything up to 50 frames either side is allowed.
constexpr std::int64_t kMaxContext = 50;
}  // namespace

Json write_frontend(const Model& model, BlobWriter& /*blob*/) {
  Json s = Json::object();
  s["context"] = model.context;
  return s;
}

Status read_frontend(const Json& section, const BlobReader& /*blob*/, Model& model) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  Result<std::int64_t> context = model_json::read_int(section, kSection, "context", 0, kMaxContext);
  if (!context.ok()) return context.status();
  model.context = static_cast<int>(*context);
  return Status::Ok();
}

Status validate_frontend(const Model& model) {
  if (model.context < 0 || model.context > kMaxContext)
    return Status::Error("frontend.context is " + std::to_string(model.context) + ", expected 0 .. " +
                         std::to_string(kMaxContext));
  return Status::Ok();
}

}  // namespace avhmm::model_sections
