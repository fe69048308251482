// Writing output files atomically: the bytes go to a temporary file beside the target, which
// is renamed over it only once complete, so an interrupted run never leaves a half file.
#pragma once

#include <string>
#include <string_view>

#include "avhmm/common/result.h"

namespace avhmm::io {

// Writes `bytes` to `path` atomically (temp file in the same folder + fsync + rename).
Status write_file_atomic(const std::string& path, std::string_view bytes);

// Reads a whole file; the error names the path and the OS reason.
Result<std::string> read_file(const std::string& path);

}  // namespace avhmm::io
