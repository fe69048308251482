// Model files on disk: NAME.json and its blob NAME.bin beside it (models/FORMAT.md).
// Reading validates everything (core load_model) and prefixes the JSON file's path to the
// error; writing is atomic per file, blob first, so a reader never finds a new document
// pointing into an old blob (an old document with a new blob fails its byte_length check).
#pragma once

#include <string>

#include "avhmm/common/result.h"
#include "avhmm/model/model.h"

namespace avhmm::io {

// "dir/NAME.json" → "dir/NAME.bin". Fails unless the path ends in ".json".
Result<std::string> blob_path_for(const std::string& json_path);

Result<Model> read_model_file(const std::string& json_path);

// Writes json_path and blob_path_for(json_path); fails, naming the file, on an invalid
// model or an I/O error.
Status write_model_file(const std::string& json_path, const Model& model);

}  // namespace avhmm::io
