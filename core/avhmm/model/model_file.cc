// load_model / serialize_model: the top level of the model file (models/FORMAT.md). Checks
// the format header and the blob's declared length, then hands each section to its reader.
#include <string>

#include "avhmm/common/json_fields.h"
#include "avhmm/model/model.h"
#include "avhmm/model/sections.h"

namespace avhmm {
namespace {

using model_json::Json;
constexpr char kFormatName[] = "avhmm-model";
constexpr char kDtype[] = "<f8";

// Returns format.version.
Result<std::int64_t> read_header(const Json& doc, std::size_t blob_size) {
  Result<const Json*> format = model_json::member(doc, "", "format");
  if (!format.ok()) return format.status();
  Result<std::string> name = model_json::read_string(**format, "format", "name");
  if (!name.ok()) return name.status();
  if (*name != kFormatName)
    return Status::Error("format.name is \"" + *name + "\", expected \"" + kFormatName + "\" (not an avhmm model)");
  Result<std::int64_t> version = model_json::read_int(**format, "format", "version", 0, 1 << 30);
  if (!version.ok()) return version.status();
  if (*version < kOldestModelFormatVersion || *version > kModelFormatVersion)
    return Status::Error("format.version " + std::to_string(*version) + " is not supported (this build reads versions " +
                         std::to_string(kOldestModelFormatVersion) + " to " + std::to_string(kModelFormatVersion) + ")");

  Result<const Json*> blob = model_json::member(doc, "", "blob");
  if (!blob.ok()) return blob.status();
  Result<std::string> dtype = model_json::read_string(**blob, "blob", "dtype");
  if (!dtype.ok()) return dtype.status();
  if (*dtype != kDtype) return Status::Error("blob.dtype is \"" + *dtype + "\", expected \"" + kDtype + "\"");
  Result<std::int64_t> length = model_json::read_int(**blob, "blob", "byte_length", 0, INT64_MAX);
  if (!length.ok()) return length.status();
  if (static_cast<std::uint64_t>(*length) != blob_size)
    return Status::Error("blob is " + std::to_string(blob_size) + " bytes, blob.byte_length says " +
                         std::to_string(*length) + " (truncated or wrong blob file?)");
  return *version;
}

}  // namespace

Status validate_model(const Model& model) {
  AVHMM_RETURN_IF_ERROR(model_sections::validate_frontend(model));
  AVHMM_RETURN_IF_ERROR(model_sections::validate_mapping(model));
  AVHMM_RETURN_IF_ERROR(model_sections::validate_hmm(model.av));
  if (model.av.audio_dim != model_sections::observed_audio_dim(model))
    return Status::Error("hmm.audio_dim is " + std::to_string(model.av.audio_dim) + " but the front end makes " +
                         std::to_string(model_sections::observed_audio_dim(model)) +
                         (model.projection ? " (frontend.projection's rows)"
                                           : " (frontend.audio_dim = cepstra × (2·context + 1))"));
  AVHMM_RETURN_IF_ERROR(model_sections::validate_visual(model));
  AVHMM_RETURN_IF_ERROR(model_sections::validate_fap(model));
  AVHMM_RETURN_IF_ERROR(model_sections::validate_inversion(model.inversion));
  return Status::Ok();
}

Result<SerializedModel> serialize_model(const Model& model) {
  AVHMM_RETURN_IF_ERROR(validate_model(model));
  model_blob::BlobWriter blob;
  Json doc = Json::object();
  doc["format"] = {{"name", kFormatName}, {"version", model_format_version(model)}};
  doc["frontend"] = model_sections::write_frontend(model, blob);
  if (model.mapping) doc["feature_mapping"] = model_sections::write_mapping(*model.mapping, blob);
  doc["visual"] = model_sections::write_visual(model.basis, blob);
  if (model.fap) doc["fap_mapping"] = model_sections::write_fap(*model.fap);
  doc["hmm"] = model_sections::write_hmm(model.av, blob);
  if (model_sections::has_inversion(model.inversion)) doc["inversion"] = model_sections::write_inversion(model.inversion);
  doc["provenance"] = model_sections::write_provenance(model.provenance);
  doc["blob"] = {{"byte_length", blob.size()}, {"dtype", kDtype}};
  SerializedModel out;
  // Replacement of invalid UTF-8 (in a corpus name, say) instead of the default abort.
  out.json = doc.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
  out.blob = blob.take();
  return out;
}

int model_format_version(const Model& model) {
  if (model.mapping) return 3;
  return model.av.visual_deltas > 0 ? 2 : 1;
}

Result<Model> load_model(std::string_view json, std::string_view blob_bytes) {
  const Json doc = Json::parse(json.begin(), json.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Status::Error("the model JSON does not parse (not a JSON document)");
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(doc, "the model document"));
  const Result<std::int64_t> version = read_header(doc, blob_bytes.size());
  if (!version.ok()) return version.status();
  const model_blob::BlobReader blob(blob_bytes);

  Model model;
  Result<const Json*> frontend = model_json::member(doc, "", "frontend");
  if (!frontend.ok()) return frontend.status();
  AVHMM_RETURN_IF_ERROR(model_sections::read_frontend(**frontend, blob, model));
  if (const auto mapping = doc.find("feature_mapping"); mapping != doc.end()) {
    if (*version < 3)
      return Status::Error("feature_mapping in a format.version " + std::to_string(*version) +
                           " file, expected format.version 3");
    AVHMM_ASSIGN(model.mapping, model_sections::read_mapping(*mapping, blob));
  }

  Result<const Json*> visual_json = model_json::member(doc, "", "visual");
  if (!visual_json.ok()) return visual_json.status();
  Result<VisualBasis> basis = model_sections::read_visual(**visual_json, blob);
  if (!basis.ok()) return basis.status();
  model.basis = std::move(*basis);

  const auto fap_json = doc.find("fap_mapping");
  if (fap_json != doc.end()) {
    Result<FapMapping> fap = model_sections::read_fap(*fap_json);
    if (!fap.ok()) return fap.status();
    model.fap = std::move(*fap);
  }

  Result<const Json*> hmm_json = model_json::member(doc, "", "hmm");
  if (!hmm_json.ok()) return hmm_json.status();
  Result<AvHmm> av = model_sections::read_hmm(**hmm_json, blob);
  if (!av.ok()) return av.status();
  model.av = std::move(*av);
  if (model.av.visual_deltas > 0 && *version < 2)
    return Status::Error("hmm.visual_deltas is " + std::to_string(model.av.visual_deltas) +
                         " in a format.version " + std::to_string(*version) + " file, expected format.version 2");

  if (const auto inversion = doc.find("inversion"); inversion != doc.end()) {
    Result<InversionDefaults> defaults = model_sections::read_inversion(*inversion);
    if (!defaults.ok()) return defaults.status();
    model.inversion = *defaults;
  }

  Result<const Json*> provenance_json = model_json::member(doc, "", "provenance");
  if (!provenance_json.ok()) return provenance_json.status();
  Result<Provenance> provenance = model_sections::read_provenance(**provenance_json);
  if (!provenance.ok()) return provenance.status();
  model.provenance = std::move(*provenance);

  AVHMM_RETURN_IF_ERROR(validate_model(model));
  return model;
}

}  // namespace avhmm
