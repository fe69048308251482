// The binary blob's writer and bounds-checked reader (see blob.h). Values are encoded
// byte by byte from their IEEE-754 bit pattern, so the file is little-endian on any host.
#include "avhmm/model/blob.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "avhmm/common/json_fields.h"

namespace avhmm::model_blob {
namespace {

constexpr std::int64_t kBytesPerValue = 8;

void append_le(std::string& out, double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

double decode_le(const char* p) {
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(p[i]);
  double value = 0;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

Json accessor(std::size_t offset, std::size_t byte_length, const Shape& shape) {
  Json a = Json::object();
  a["offset"] = offset;
  a["byte_length"] = byte_length;
  a["shape"] = shape;
  return a;
}

// The product of `shape` in values, or -1 when it would exceed `limit`.
std::int64_t checked_count(const Shape& shape, std::int64_t limit) {
  std::int64_t count = 1;
  for (std::int64_t d : shape) {
    if (d < 0) return -1;
    if (d != 0 && count > limit / d) return -1;
    count *= d;
  }
  return count;
}

// "row 3, column 1" style location of flat index i in a row-major array.
std::string index_string(const Shape& shape, std::int64_t flat) {
  std::vector<std::int64_t> index(shape.size());
  for (std::size_t k = shape.size(); k-- > 0;) {
    index[k] = shape[k] ? flat % shape[k] : 0;
    flat = shape[k] ? flat / shape[k] : 0;
  }
  std::string out = "[";
  for (std::size_t k = 0; k < index.size(); ++k) out += (k ? ", " : "") + std::to_string(index[k]);
  return out + "]";
}

}  // namespace

std::string shape_string(const Shape& shape) {
  std::string out = "[";
  for (std::size_t k = 0; k < shape.size(); ++k) out += (k ? ", " : "") + std::to_string(shape[k]);
  return out + "]";
}

Json BlobWriter::add(const double* row_major, const Shape& shape) {
  const std::int64_t count = checked_count(shape, std::numeric_limits<std::int64_t>::max() / kBytesPerValue);
  assert(count >= 0);
  const std::size_t offset = bytes_.size();
  bytes_.reserve(offset + static_cast<std::size_t>(count * kBytesPerValue));
  for (std::int64_t i = 0; i < count; ++i) append_le(bytes_, row_major[i]);
  return accessor(offset, static_cast<std::size_t>(count * kBytesPerValue), shape);
}

Json BlobWriter::add_vector(const Eigen::VectorXd& v) { return add(v.data(), {v.size()}); }

Json BlobWriter::add_matrix(const Eigen::MatrixXd& m) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = m;
  return add(row_major.data(), {m.rows(), m.cols()});
}

Json BlobWriter::add_matrices(const std::vector<Eigen::MatrixXd>& ms, int rows, int cols) {
  std::vector<double> values;
  values.reserve(ms.size() * rows * cols);
  for (const Eigen::MatrixXd& m : ms) {
    assert(m.rows() == rows && m.cols() == cols);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) values.push_back(m(r, c));
  }
  return add(values.data(), {static_cast<std::int64_t>(ms.size()), rows, cols});
}

Json BlobWriter::add_diagonals(const std::vector<Eigen::MatrixXd>& ms, int dim) {
  std::vector<double> values;
  values.reserve(ms.size() * dim);
  for (const Eigen::MatrixXd& m : ms) {
    assert(m.rows() == dim && m.cols() == dim);
    for (int d = 0; d < dim; ++d) values.push_back(m(d, d));
  }
  return add(values.data(), {static_cast<std::int64_t>(ms.size()), dim});
}

Result<std::vector<double>> BlobReader::read(const Json& object, std::string_view parent, std::string_view key,
                                             const Shape& expected, std::string_view meaning) const {
  using model_json::join_path;
  const std::string path = join_path(parent, key);
  Result<const Json*> field = model_json::member(object, parent, key);
  if (!field.ok()) return field.status();
  const Json& a = **field;
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(a, path));

  // The declared shape must be the one the rest of the document implies.
  Result<const Json*> shape_field = model_json::member(a, path, "shape");
  if (!shape_field.ok()) return shape_field.status();
  const Json& shape_json = **shape_field;
  if (!shape_json.is_array()) return Status::Error(path + ".shape is " + shape_json.type_name() + ", expected an array");
  Shape shape;
  for (std::size_t k = 0; k < shape_json.size(); ++k) {
    const Json& d = shape_json[k];
    if (!d.is_number_integer() || (!d.is_number_unsigned() && d.get<std::int64_t>() < 0) ||
        (d.is_number_unsigned() && d.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())))
      return Status::Error(path + ".shape[" + std::to_string(k) + "] is not a non-negative integer");
    shape.push_back(d.get<std::int64_t>());
  }
  if (shape != expected)
    return Status::Error(path + " has shape " + shape_string(shape) + ", expected " + shape_string(expected) + " (" +
                         std::string(meaning) + ")");

  const std::int64_t size = static_cast<std::int64_t>(bytes_.size());
  Result<std::int64_t> offset = model_json::read_int(a, path, "offset", 0, std::numeric_limits<std::int64_t>::max());
  if (!offset.ok()) return offset.status();
  Result<std::int64_t> byte_length =
      model_json::read_int(a, path, "byte_length", 0, std::numeric_limits<std::int64_t>::max());
  if (!byte_length.ok()) return byte_length.status();
  const std::int64_t count = checked_count(shape, std::numeric_limits<std::int64_t>::max() / kBytesPerValue);
  if (count < 0 || *byte_length != count * kBytesPerValue)
    return Status::Error(path + ".byte_length is " + std::to_string(*byte_length) + ", expected " +
                         (count < 0 ? std::string("8 × the element count of ") + shape_string(shape)
                                    : std::to_string(count * kBytesPerValue)) +
                         " (8 bytes per float64 of shape " + shape_string(shape) + ")");
  // Written so that nothing overflows: offset <= size and byte_length <= size - offset.
  if (*offset > size || *byte_length > size - *offset)
    return Status::Error("blob is " + std::to_string(size) + " bytes, " + path + " needs bytes " +
                         std::to_string(*offset) + ".." +
                         (*byte_length > std::numeric_limits<std::int64_t>::max() - *offset
                              ? std::string("beyond 2^63")
                              : std::to_string(*offset + *byte_length)));

  std::vector<double> values(static_cast<std::size_t>(count));
  const char* base = bytes_.data() + *offset;
  for (std::int64_t i = 0; i < count; ++i) {
    values[i] = decode_le(base + i * kBytesPerValue);
    if (!std::isfinite(values[i]))
      return Status::Error(path + index_string(shape, i) + " is " + (std::isnan(values[i]) ? "NaN" : "infinite") +
                           ", expected a finite number");
  }
  return values;
}

Result<Eigen::VectorXd> BlobReader::read_vector(const Json& object, std::string_view parent, std::string_view key,
                                                std::int64_t n, std::string_view meaning) const {
  Result<std::vector<double>> values = read(object, parent, key, {n}, meaning);
  if (!values.ok()) return values.status();
  return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(values->data(), n));
}

Result<Eigen::MatrixXd> BlobReader::read_matrix(const Json& object, std::string_view parent, std::string_view key,
                                                std::int64_t rows, std::int64_t cols, std::string_view meaning) const {
  Result<std::vector<double>> values = read(object, parent, key, {rows, cols}, meaning);
  if (!values.ok()) return values.status();
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::MatrixXd(Eigen::Map<const RowMajor>(values->data(), rows, cols));
}

}  // namespace avhmm::model_blob
