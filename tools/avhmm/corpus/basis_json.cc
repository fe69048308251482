#include "avhmm/corpus/basis_json.h"

#include "avhmm/corpus/corpus.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/common/json_fields.h"

namespace avhmm::corpus {

using Json = nlohmann::json;
namespace mj = avhmm::model_json;

namespace {

Json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// A numeric array of exactly `size` finite numbers.
Result<Eigen::VectorXd> read_vector(const Json& a, const std::string& path, Eigen::Index size) {
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != size)
    return Status::Error(path + " is not an array of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!a[i].is_number()) return Status::Error(path + "[" + std::to_string(i) + "] is not a number");
    v(i) = a[i].get<double>();
    if (!std::isfinite(v(i))) return Status::Error(path + "[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

}  // namespace

Json basis_to_json(const VisualBasis& basis) {
  Json j = Json::object();
  j["format"] = "avhmm-visual-basis";
  j["version"] = 1;
  j["mark_names"] = basis.marks.names;
  j["mark_dim"] = basis.marks.dim;
  j["num_components"] = basis.num_components();
  j["neutral"] = vector_json(basis.neutral);
  Json components = Json::array();
  for (int k = 0; k < basis.num_components(); ++k) components.push_back(vector_json(basis.components.col(k)));
  j["components"] = components;
  Json head = Json::object();
  head["motion"] = head_motion_name(basis.head.motion);
  head["marks"] = basis.head.marks;
  Json positions = Json::array();
  for (Eigen::Index r = 0; r < basis.head.positions.rows(); ++r)
    positions.push_back(vector_json(basis.head.positions.row(r).transpose()));
  head["positions"] = positions;
  j["head"] = head;
  return j;
}

Result<VisualBasis> basis_from_json(const Json& j, const std::string& name) {
  AVHMM_RETURN_IF_ERROR(mj::expect_object(j, name));
  auto format = mj::read_string(j, name, "format");
  if (!format.ok()) return format.status();
  if (*format != "avhmm-visual-basis")
    return Status::Error(name + ": format is \"" + *format + "\", expected \"avhmm-visual-basis\"");
  VisualBasis basis;
  auto names = mj::read_string_array(j, name, "mark_names");
  if (!names.ok()) return names.status();
  basis.marks.names = std::move(*names);
  auto dim = mj::read_int(j, name, "mark_dim", 2, 3);
  if (!dim.ok()) return dim.status();
  basis.marks.dim = static_cast<int>(*dim);
  const Eigen::Index size = basis.marks.face_size();
  auto k = mj::read_int(j, name, "num_components", 1, std::max<Eigen::Index>(size, 1));
  if (!k.ok()) return k.status();
  auto neutral = mj::member(j, name, "neutral");
  if (!neutral.ok()) return neutral.status();
  auto f0 = read_vector(**neutral, mj::join_path(name, "neutral"), size);
  if (!f0.ok()) return f0.status();
  basis.neutral = std::move(*f0);
  auto components = mj::member(j, name, "components");
  if (!components.ok()) return components.status();
  const std::string cp = mj::join_path(name, "components");
  if (!(*components)->is_array() || static_cast<std::int64_t>((*components)->size()) != *k)
    return Status::Error(cp + " is not an array of num_components = " + std::to_string(*k) + " vectors");
  basis.components.resize(size, *k);
  for (std::int64_t c = 0; c < *k; ++c) {
    auto u = read_vector((**components)[c], cp + "[" + std::to_string(c) + "]", size);
    if (!u.ok()) return u.status();
    basis.components.col(c) = *u;
  }
  auto head = mj::member(j, name, "head");
  if (!head.ok()) return head.status();
  const std::string hp = mj::join_path(name, "head");
  AVHMM_RETURN_IF_ERROR(mj::expect_object(**head, hp));
  auto motion_name = mj::read_string(**head, hp, "motion");
  if (!motion_name.ok()) return motion_name.status();
  auto motion = parse_head_motion(*motion_name);
  if (!motion.ok()) return Status::Error(hp + ".motion: " + motion.message());
  basis.head.motion = *motion;
  auto marks = mj::member(**head, hp, "marks");
  if (!marks.ok()) return marks.status();
  if (!(*marks)->is_array()) return Status::Error(hp + ".marks is not an array of mark indices");
  for (size_t i = 0; i < (*marks)->size(); ++i) {
    const Json& m = (**marks)[i];
    if (!m.is_number_integer() || m.get<std::int64_t>() < 0 || m.get<std::int64_t>() >= basis.marks.num_marks())
      return Status::Error(hp + ".marks[" + std::to_string(i) + "] is not a mark index in 0.." +
                           std::to_string(basis.marks.num_marks() - 1));
    basis.head.marks.push_back(static_cast<int>(m.get<std::int64_t>()));
  }
  auto positions = mj::member(**head, hp, "positions");
  if (!positions.ok()) return positions.status();
  if (!(*positions)->is_array() || (*positions)->size() != basis.head.marks.size())
    return Status::Error(hp + ".positions is not an array of " + std::to_string(basis.head.marks.size()) + " points");
  basis.head.positions.resize(basis.head.marks.size(), basis.marks.dim);
  for (size_t r = 0; r < basis.head.marks.size(); ++r) {
    auto p = read_vector((**positions)[r], hp + ".positions[" + std::to_string(r) + "]", basis.marks.dim);
    if (!p.ok()) return p.status();
    basis.head.positions.row(r) = p->transpose();
  }
  const Status valid = validate_visual_basis(basis);
  if (!valid.ok()) return Status::Error(name + ": " + valid.message());
  return basis;
}

Status write_basis(const std::string& path, const VisualBasis& basis, const Json& build_info) {
  Json j = basis_to_json(basis);
  j["build"] = build_info;
  return io::write_file_atomic(path, j.dump(1) + "\n");
}

Result<VisualBasis> read_basis(const std::string& path) {
  auto text = io::read_file(path);
  if (!text.ok()) return text.status();
  const Json j = Json::parse(*text, nullptr, false);
  if (j.is_discarded()) return Status::Error(path + ": not valid JSON");
  return basis_from_json(j, path);
}

}  // namespace avhmm::corpus
