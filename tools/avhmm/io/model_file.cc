// NAME.json + NAME.bin: reading and atomic writing of model files (see model_file.h).
#include "avhmm/io/model_file.h"

#include "avhmm/io/atomic_file.h"

namespace avhmm::io {

namespace {
constexpr char kJsonSuffix[] = ".json";
constexpr std::size_t kJsonSuffixLength = sizeof kJsonSuffix - 1;
}  // namespace

Result<std::string> blob_path_for(const std::string& json_path) {
  if (json_path.size() <= kJsonSuffixLength ||
      json_path.compare(json_path.size() - kJsonSuffixLength, kJsonSuffixLength, kJsonSuffix) != 0)
    return Status::Error(json_path + ": a model file name must end in .json (its blob NAME.bin goes beside it)");
  return json_path.substr(0, json_path.size() - kJsonSuffixLength) + ".bin";
}

Result<Model> read_model_file(const std::string& json_path) {
  Result<std::string> blob_path = blob_path_for(json_path);
  if (!blob_path.ok()) return blob_path.status();
  Result<std::string> json = read_file(json_path);
  if (!json.ok()) return json.status();
  Result<std::string> blob = read_file(*blob_path);
  if (!blob.ok()) return Status::Error(blob.message() + " (the blob of " + json_path + ")");
  Result<Model> model = load_model(*json, *blob);
  if (!model.ok()) return Status::Error(json_path + ": " + model.message());
  return model;
}

Status write_model_file(const std::string& json_path, const Model& model) {
  Result<std::string> blob_path = blob_path_for(json_path);
  if (!blob_path.ok()) return blob_path.status();
  Result<SerializedModel> file = serialize_model(model);
  if (!file.ok()) return Status::Error(json_path + ": cannot write an invalid model: " + file.message());
  AVHMM_RETURN_IF_ERROR(write_file_atomic(*blob_path, file->blob));
  return write_file_atomic(json_path, file->json);
}

}  // namespace avhmm::io
