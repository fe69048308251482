// The "feature_mapping" section (optional, format version 3): the noisy → clean mapping of
// the normalised MFCC frames (frontend/feature_mapping.h), K components over C cepstra.
#include <string>

#include "avhmm/common/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {
constexpr char kSection[] = "feature_mapping";
}

Json write_mapping(const FeatureMapping& mapping, BlobWriter& blob) {
  return {{"kind", "splice"},
          {"components", mapping.components()},
          {"dim", mapping.dim()},
          {"weights", blob.add_vector(mapping.weights)},
          {"means", blob.add_matrix(mapping.means)},
          {"variances", blob.add_matrix(mapping.variances)},
          {"offsets", blob.add_matrix(mapping.offsets)}};
}

Result<FeatureMapping> read_mapping(const Json& section, const BlobReader& blob) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  Result<std::string> kind = model_json::read_string(section, kSection, "kind");
  if (!kind.ok()) return kind.status();
  if (*kind != "splice") return Status::Error("feature_mapping.kind is \"" + *kind + "\", expected \"splice\"");
  Result<std::int64_t> k = model_json::read_int(section, kSection, "components", 1, 4096);
  if (!k.ok()) return k.status();
  Result<std::int64_t> d = model_json::read_int(section, kSection, "dim", 1, 1 << 16);
  if (!d.ok()) return d.status();
  FeatureMapping m;
  AVHMM_ASSIGN(m.weights, blob.read_vector(section, kSection, "weights", *k, "[components]"));
  AVHMM_ASSIGN(m.means, blob.read_matrix(section, kSection, "means", *k, *d, "[components, dim]"));
  AVHMM_ASSIGN(m.variances, blob.read_matrix(section, kSection, "variances", *k, *d, "[components, dim]"));
  AVHMM_ASSIGN(m.offsets, blob.read_matrix(section, kSection, "offsets", *k, *d, "[components, dim]"));
  return m;
}

Status validate_mapping(const Model& model) {
  if (!model.mapping) return Status::Ok();
  Status valid = validate(*model.mapping);
  if (!valid.ok()) return Status::Error("feature_mapping: " + valid.message());
  const int cepstra = model.mfcc.num_ceps + (model.mfcc.include_c0 ? 1 : 0);
  if (model.mapping->dim() != cepstra)
    return Status::Error("feature_mapping.dim is " + std::to_string(model.mapping->dim()) + ", expected " +
                         std::to_string(cepstra) + " (the MFCC frame's cepstra)");
  if (model.normalization && model.normalization->dim() != cepstra)
    return Status::Error("feature_mapping needs frontend.normalization of the MFCC frames (" + std::to_string(cepstra) +
                         " dimensions), not of the stacked ones");
  return Status::Ok();
}

}  // namespace avhmm::model_sections
