// The optional "fap_mapping" section: which marks are which MPEG-4 feature points, their
// neutral positions and the FAPUs. Its JSON form belongs to the fap area
// (fap/fap_mapping_json.h); the model file adds that it describes the basis's marks.
#include "avhmm/fap/fap_mapping_json.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

Json write_fap(const FapMapping& mapping) { return fap_mapping_to_json(mapping); }

Result<FapMapping> read_fap(const Json& section) { return fap_mapping_from_json(section, "fap_mapping"); }

Status validate_fap(const Model& model) {
  if (!model.fap) return Status::Ok();
  const Status status = validate_fap_mapping(*model.fap);
  if (!status.ok()) return Status::Error("fap_mapping: " + status.message());
  const FapMapping& fap = *model.fap;
  const MarkLayout& marks = model.basis.marks;
  if (fap.dim != marks.dim || fap.num_marks() != marks.num_marks())
    return Status::Error("fap_mapping has " + std::to_string(fap.num_marks()) + " marks of dim " +
                         std::to_string(fap.dim) + ", visual has " + std::to_string(marks.num_marks()) +
                         " of dim " + std::to_string(marks.dim) + " (they must describe the same marks)");
  for (int p = 0; p < marks.num_marks(); ++p)
    if (fap.mark_names[p] != marks.names[p])
      return Status::Error("fap_mapping.mark_names[" + std::to_string(p) + "] is \"" + fap.mark_names[p] +
                           "\" but visual.mark_names[" + std::to_string(p) + "] is \"" + marks.names[p] + "\"");
  return Status::Ok();
}

}  // namespace avhmm::model_sections
