// libFuzzer target over the model loader: any bytes must either load as a valid model or
// be refused with a message — never crash, hang or read out of bounds (ASan, UBSan and
// Eigen's checks are on). What loads must serialise and load back to the same bytes.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "avhmm/model/model.h"
#include "fuzz_input.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& message) {
  std::fprintf(stderr, "model_loader_fuzz: %s: %s\n", what, message.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const avhmm::fuzz::ModelInput input =
      avhmm::fuzz::split_input(std::string_view(reinterpret_cast<const char*>(data), size));
  const avhmm::Result<avhmm::Model> model = avhmm::load_model(input.json, input.blob);
  if (!model.ok()) {
    if (model.message().empty()) fail("refused without a message", "");
    return 0;
  }
  const avhmm::Status valid = avhmm::validate_model(*model);
  if (!valid.ok()) fail("loaded an invalid model", valid.message());
  const avhmm::Result<avhmm::SerializedModel> file = avhmm::serialize_model(*model);
  if (!file.ok()) fail("a loaded model does not serialise", file.message());
  const avhmm::Result<avhmm::Model> again = avhmm::load_model(file->json, file->blob);
  if (!again.ok()) fail("a re-serialised model does not load", again.message());
  const avhmm::Result<avhmm::SerializedModel> file2 = avhmm::serialize_model(*again);
  if (!file2.ok() || file2->json != file->json || file2->blob != file->blob)
    fail("serialise → load → serialise changed the bytes", "");
  return 0;
}
