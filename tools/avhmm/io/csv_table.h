// Numeric CSV tables with a header row: the CLI's feature, mark and trajectory files.
// Writing is atomic; reading reports the file, line and column of anything malformed.
// Empty cells and "nan" read as NaN (missing values), never as zero.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm::io {

struct CsvTable {
  std::vector<std::string> header;
  Eigen::MatrixXd values;  // [rows, header.size()]
};

// Formats with up to 9 significant digits (%.9g): round trips float32 exactly.
std::string format_csv(const CsvTable& table);
Status write_csv(const std::string& path, const CsvTable& table);

// Parses `text`; `name` (usually the path) goes into error messages.
Result<CsvTable> parse_csv(const std::string& text, const std::string& name);
Result<CsvTable> read_csv(const std::string& path);

}  // namespace avhmm::io
