// libFuzzer target over the session importer (tools/avhmm/corpus/import_session.h,
// docs/session-format.md): the zip reader, the manifest, frames.csv and vertices.f32
// readers, and the core's take_to_corpus on what they read. Any input must give a corpus
// or be refused with a message — never crash, hang or read out of bounds.
//
// An input is either a zip as it is (first byte 'P', as every zip starts), or — so that
// mutations reach past the zip's CRC-32 checks — the session's files separated by NUL
// bytes, session.json \0 frames.csv \0 vertices.f32 (the rest), which the harness packs
// into a stored zip with correct CRCs (session_zip_pack.h; without audio.wav, so with
// "samples": 0).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "avhmm/corpus/import_session.h"
#include "session_zip_pack.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& message) {
  std::fprintf(stderr, "session_zip_fuzz: %s: %s\n", what, message.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string zip = !input.empty() && input[0] == 'P' ? input : avhmm::fuzz::pack_session(input);
  const avhmm::Result<avhmm::corpus::Session> session = avhmm::corpus::read_session_zip(zip, "fuzz.zip");
  if (!session.ok()) {
    if (session.message().rfind("fuzz.zip", 0) != 0) fail("a refusal does not name the zip", session.message());
    return 0;
  }
  const avhmm::Result<avhmm::TakeCorpus> corpus = avhmm::take_to_corpus(session->take, session->options);
  if (!corpus.ok() && corpus.message().empty()) fail("take_to_corpus refused without a message", "");
  return 0;
}
