// libFuzzer target over the corpus.json reader (tools/avhmm/corpus/corpus.h,
// parse_corpus_json; docs/corpus.md): any text must be read as a valid corpus description
// or be refused with a message — never crash, hang or read out of bounds. What is read
// must format and read back to the same text.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "avhmm/corpus/corpus.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& message) {
  std::fprintf(stderr, "corpus_json_fuzz: %s: %s\n", what, message.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const avhmm::Result<avhmm::corpus::CorpusInfo> info = avhmm::corpus::parse_corpus_json(text, "fuzz");
  if (!info.ok()) {
    if (info.message().empty()) fail("refused without a message", "");
    return 0;
  }
  const std::string formatted = avhmm::corpus::format_corpus_json(*info);
  const avhmm::Result<avhmm::corpus::CorpusInfo> again = avhmm::corpus::parse_corpus_json(formatted, "again");
  if (!again.ok()) fail("a corpus read does not read back after formatting", again.message());
  if (avhmm::corpus::format_corpus_json(*again) != formatted) fail("read → format → read → format changed the text", "");
  return 0;
}
