// The "visual" section: the visual basis f = f_0 + U o_v — mark names and dimension, the
// neutral face f_0, the components U and the head-motion reference used to normalise
// tracked frames before fitting.
#include "avhmm/common/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {

constexpr char kSection[] = "visual";
constexpr char kHead[] = "visual.head";
constexpr std::int64_t kMaxMarks = 100000;
constexpr std::int64_t kMaxComponents = 100000;

Result<HeadReference> read_head(const Json& visual, const BlobReader& blob, std::int64_t num_marks, int dim) {
  Result<const Json*> head_json = model_json::member(visual, kSection, "head");
  if (!head_json.ok()) return head_json.status();
  const Json& h = **head_json;
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(h, kHead));
  Result<std::string> motion = model_json::read_string(h, kHead, "motion");
  if (!motion.ok()) return motion.status();
  HeadReference head;
  if (*motion == "none") head.motion = HeadMotion::kNone;
  else if (*motion == "translation") head.motion = HeadMotion::kTranslation;
  else if (*motion == "rigid") head.motion = HeadMotion::kRigid;
  else if (*motion == "similarity") head.motion = HeadMotion::kSimilarity;
  else
    return Status::Error("visual.head.motion is \"" + *motion +
                         "\", expected \"none\", \"translation\", \"rigid\" or \"similarity\"");
  Result<const Json*> marks = model_json::member(h, kHead, "marks");
  if (!marks.ok()) return marks.status();
  if (!(*marks)->is_array()) return Status::Error("visual.head.marks is not an array of mark indices");
  for (std::size_t i = 0; i < (*marks)->size(); ++i) {
    const Json& m = (**marks)[i];
    if (!m.is_number_integer() || m.get<std::int64_t>() < 0 || m.get<std::int64_t>() >= num_marks)
      return Status::Error("visual.head.marks[" + std::to_string(i) + "] is not a mark index in 0 .. " +
                           std::to_string(num_marks - 1));
    head.marks.push_back(static_cast<int>(m.get<std::int64_t>()));
  }
  Result<Eigen::MatrixXd> positions = blob.read_matrix(h, kHead, "positions", static_cast<std::int64_t>(head.marks.size()),
                                                       dim, "reference marks, marks.dim");
  if (!positions.ok()) return positions.status();
  head.positions = std::move(*positions);
  return head;
}

}  // namespace

Json write_visual(const VisualBasis& basis, BlobWriter& blob) {
  Json s = Json::object();
  s["mark_names"] = basis.marks.names;
  s["mark_dim"] = basis.marks.dim;
  s["face_size"] = basis.marks.face_size();
  s["num_components"] = basis.num_components();
  s["neutral"] = blob.add_vector(basis.neutral);
  s["components"] = blob.add_matrix(basis.components);
  Json head = Json::object();
  head["motion"] = head_motion_name(basis.head.motion);
  head["marks"] = basis.head.marks;
  // A kNone reference may carry no positions at all; store them as [R, dim] regardless.
  const Eigen::MatrixXd positions = basis.head.positions.size() == 0
                                        ? Eigen::MatrixXd::Zero(basis.head.marks.size(), basis.marks.dim)
                                        : basis.head.positions;
  head["positions"] = blob.add_matrix(positions);
  s["head"] = head;
  return s;
}

Result<VisualBasis> read_visual(const Json& section, const BlobReader& blob) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  VisualBasis basis;
  Result<std::vector<std::string>> names = model_json::read_string_array(section, kSection, "mark_names");
  if (!names.ok()) return names.status();
  if (names->empty() || static_cast<std::int64_t>(names->size()) > kMaxMarks)
    return Status::Error("visual.mark_names has " + std::to_string(names->size()) + " names, expected 1 .. " +
                         std::to_string(kMaxMarks));
  basis.marks.names = std::move(*names);
  Result<std::int64_t> dim = model_json::read_int(section, kSection, "mark_dim", 2, 3);
  if (!dim.ok()) return dim.status();
  basis.marks.dim = static_cast<int>(*dim);
  const std::int64_t size = basis.marks.face_size();
  Result<std::int64_t> face_size = model_json::read_int(section, kSection, "face_size", 1, kMaxMarks * 3);
  if (!face_size.ok()) return face_size.status();
  if (*face_size != size)
    return Status::Error("visual.face_size is " + std::to_string(*face_size) + ", expected " + std::to_string(size) +
                         " (mark_names × mark_dim)");
  Result<std::int64_t> k = model_json::read_int(section, kSection, "num_components", 1, kMaxComponents);
  if (!k.ok()) return k.status();
  Result<Eigen::VectorXd> neutral = blob.read_vector(section, kSection, "neutral", size, "face_size");
  if (!neutral.ok()) return neutral.status();
  basis.neutral = std::move(*neutral);
  Result<Eigen::MatrixXd> u = blob.read_matrix(section, kSection, "components", size, *k, "face_size, num_components");
  if (!u.ok()) return u.status();
  basis.components = std::move(*u);
  Result<HeadReference> head = read_head(section, blob, basis.marks.num_marks(), basis.marks.dim);
  if (!head.ok()) return head.status();
  basis.head = std::move(*head);
  return basis;
}

Status validate_visual(const Model& model) {
  const Status basis = validate_visual_basis(model.basis);
  if (!basis.ok()) return Status::Error("visual: " + basis.message());
  if (model.av.visual_deltas > 0 && model.basis.num_components() != model.av.track_dim())
    return Status::Error("visual.num_components is " + std::to_string(model.basis.num_components()) +
                         " but hmm.visual_dim is " + std::to_string(model.av.visual_dim()) + " with visual_deltas " +
                         std::to_string(model.av.visual_deltas) +
                         " (the HMM's visual block must be the basis coefficients and their deltas)");
  if (model.basis.num_components() != model.av.track_dim())
    return Status::Error("visual.num_components is " + std::to_string(model.basis.num_components()) +
                         " but hmm.visual_dim is " + std::to_string(model.av.visual_dim()) +
                         " (the HMM's visual block must be the basis coefficients)");
  return Status::Ok();
}

}  // namespace avhmm::model_sections
