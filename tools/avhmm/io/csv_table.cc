#include "avhmm/io/csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "avhmm/io/atomic_file.h"

namespace avhmm::io {

std::string format_csv(const CsvTable& table) {
  std::string out;
  for (size_t c = 0; c < table.header.size(); ++c) out += (c ? "," : "") + table.header[c];
  out += "\n";
  char buffer[32];
  for (Eigen::Index r = 0; r < table.values.rows(); ++r) {
    for (Eigen::Index c = 0; c < table.values.cols(); ++c) {
      const double v = table.values(r, c);
      if (std::isnan(v)) {
        std::snprintf(buffer, sizeof(buffer), "%s", "nan");
      } else {
        std::snprintf(buffer, sizeof(buffer), "%.9g", v);
      }
      if (c) out += ',';
      out += buffer;
    }
    out += '\n';
  }
  return out;
}

Status write_csv(const std::string& path, const CsvTable& table) {
  if (static_cast<Eigen::Index>(table.header.size()) != table.values.cols()) {
    return Status::Error("cannot write " + path + ": " + std::to_string(table.header.size()) + " header names for " +
                         std::to_string(table.values.cols()) + " columns");
  }
  return write_file_atomic(path, format_csv(table));
}

namespace {

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

Result<CsvTable> parse_csv(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  CsvTable table;
  if (!std::getline(in, line) || trim(line).empty()) return Status::Error(name + ": empty file, expected a header row");
  for (const std::string& cell : split_line(line)) table.header.push_back(trim(cell));
  const size_t columns = table.header.size();
  std::vector<double> values;
  size_t line_number = 1, rows = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = split_line(line);
    if (cells.size() != columns) {
      return Status::Error(name + ":" + std::to_string(line_number) + ": " + std::to_string(cells.size()) +
                           " columns, expected " + std::to_string(columns) + " as in the header");
    }
    for (size_t c = 0; c < columns; ++c) {
      const std::string cell = trim(cells[c]);
      if (cell.empty() || cell == "nan" || cell == "NaN" || cell == "NA") {
        values.push_back(std::nan(""));
        continue;
      }
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0' || errno == ERANGE || std::isinf(v)) {
        return Status::Error(name + ":" + std::to_string(line_number) + ": column " + std::to_string(c + 1) + " (" +
                             table.header[c] + ") is '" + cell + "', expected a finite number or empty");
      }
      values.push_back(v);
    }
    ++rows;
  }
  table.values = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(columns));
  return table;
}

Result<CsvTable> read_csv(const std::string& path) {
  auto text = read_file(path);
  if (!text.ok()) return text.status();
  return parse_csv(*text, path);
}

}  // namespace avhmm::io
