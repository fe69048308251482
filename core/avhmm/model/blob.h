// The model file's binary blob: every array of the model, float64 little-endian, row-major,
// concatenated. The JSON document refers to each array by an accessor
//   {"offset": BYTES, "byte_length": BYTES, "shape": [d0, d1, ...]}
// (like glTF's bufferViews + accessors, with one buffer and one component type), so a
// reader needs only a JSON parser and numpy (models/FORMAT.md).
//
// BlobWriter appends arrays and returns their accessors; BlobReader checks an accessor
// against the shape the rest of the document implies, bounds-checks it against the blob
// and decodes it, refusing non-finite values. Neither ever reads outside the blob.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"

namespace avhmm::model_blob {

using Json = nlohmann::json;
using Shape = std::vector<std::int64_t>;

// "[8, 3]"
std::string shape_string(const Shape& shape);

class BlobWriter {
 public:
  // Appends `count` doubles given in row-major order with the given shape.
  Json add(const double* row_major, const Shape& shape);
  Json add_vector(const Eigen::VectorXd& v);                    // shape [n]
  Json add_matrix(const Eigen::MatrixXd& m);                    // shape [rows, cols]
  Json add_matrices(const std::vector<Eigen::MatrixXd>& ms, int rows, int cols);  // [n, rows, cols]
  Json add_diagonals(const std::vector<Eigen::MatrixXd>& ms, int dim);           // [n, dim]

  std::size_t size() const { return bytes_.size(); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class BlobReader {
 public:
  explicit BlobReader(std::string_view bytes) : bytes_(bytes) {}

  std::size_t size() const { return bytes_.size(); }

  // Reads object[key] as an array of exactly `expected` shape; `path` is the field's dotted
  // name for messages ("hmm.means"), `meaning` says where the shape comes from ("N*M, D").
  // Returns the values in row-major order.
  Result<std::vector<double>> read(const Json& object, std::string_view parent, std::string_view key,
                                   const Shape& expected, std::string_view meaning) const;
  Result<Eigen::VectorXd> read_vector(const Json& object, std::string_view parent, std::string_view key,
                                      std::int64_t n, std::string_view meaning) const;
  Result<Eigen::MatrixXd> read_matrix(const Json& object, std::string_view parent, std::string_view key,
                                      std::int64_t rows, std::int64_t cols, std::string_view meaning) const;

 private:
  std::string_view bytes_;
};

}  // namespace avhmm::model_blob
