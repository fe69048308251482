// Checked JSON field reads (see json_fields.h): type and range checks before every access.
#include "avhmm/common/json_fields.h"

#include <cmath>
#include <limits>

namespace avhmm::model_json {

std::string join_path(std::string_view parent, std::string_view key) {
  std::string path(parent);
  if (!path.empty()) path += '.';
  path += key;
  return path;
}

namespace {

const char* type_name(const Json& value) {
  // nlohmann's type_name() is noexcept and covers every type, discarded included.
  return value.type_name();
}

}  // namespace

Status expect_object(const Json& value, std::string_view path) {
  if (value.is_object()) return Status::Ok();
  return Status::Error(std::string(path) + " is " + type_name(value) + ", expected an object");
}

Result<const Json*> member(const Json& object, std::string_view parent, std::string_view key) {
  AVHMM_RETURN_IF_ERROR(expect_object(object, parent.empty() ? "the model document" : parent));
  const auto it = object.find(std::string(key));
  if (it == object.end()) return Status::Error(join_path(parent, key) + " is missing");
  return &*it;
}

Result<std::int64_t> read_int(const Json& object, std::string_view parent, std::string_view key,
                              std::int64_t min, std::int64_t max) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  const Json& v = **field;
  const std::string path = join_path(parent, key);
  std::int64_t value = 0;
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return Status::Error(path + " " + std::to_string(u) + " is out of range [" + std::to_string(min) +
                           ", " + std::to_string(max) + "]");
    value = static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    value = v.get<std::int64_t>();
  } else {
    return Status::Error(path + " is " + type_name(v) + ", expected an integer");
  }
  if (value < min || value > max)
    return Status::Error(path + " " + std::to_string(value) + " is out of range [" + std::to_string(min) + ", " +
                         std::to_string(max) + "]");
  return value;
}

Result<std::uint64_t> read_uint64(const Json& object, std::string_view parent, std::string_view key) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  const Json& v = **field;
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0) return static_cast<std::uint64_t>(v.get<std::int64_t>());
  return Status::Error(join_path(parent, key) + " is " + (v.is_number_integer() ? "negative" : type_name(v)) +
                       ", expected a non-negative integer");
}

Result<double> read_number(const Json& object, std::string_view parent, std::string_view key) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  const Json& v = **field;
  if (!v.is_number()) return Status::Error(join_path(parent, key) + " is " + type_name(v) + ", expected a number");
  const double value = v.get<double>();
  // The parser turns 1e999 into inf; a model holds only finite numbers.
  if (!std::isfinite(value)) return Status::Error(join_path(parent, key) + " is not finite");
  return value;
}

Result<bool> read_bool(const Json& object, std::string_view parent, std::string_view key) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  if (!(*field)->is_boolean())
    return Status::Error(join_path(parent, key) + " is " + type_name(**field) + ", expected true or false");
  return (*field)->get<bool>();
}

Result<std::string> read_string(const Json& object, std::string_view parent, std::string_view key) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  if (!(*field)->is_string())
    return Status::Error(join_path(parent, key) + " is " + type_name(**field) + ", expected a string");
  return (*field)->get<std::string>();
}

Result<std::vector<std::string>> read_string_array(const Json& object, std::string_view parent,
                                                   std::string_view key) {
  Result<const Json*> field = member(object, parent, key);
  if (!field.ok()) return field.status();
  const Json& v = **field;
  const std::string path = join_path(parent, key);
  if (!v.is_array()) return Status::Error(path + " is " + type_name(v) + ", expected an array of strings");
  std::vector<std::string> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string())
      return Status::Error(path + "[" + std::to_string(i) + "] is " + type_name(v[i]) + ", expected a string");
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

}  // namespace avhmm::model_json
