// libFuzzer target over the .fap reader (core/avhmm/fap/fap_stream.h): any text must parse
// or be refused with a message naming the source — never crash, hang or read out of
// bounds. A stream read without warnings (every value in range) must format, and its text
// must read back to the same text.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "avhmm/fap/fap_stream.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& message) {
  std::fprintf(stderr, "fap_reader_fuzz: %s: %s\n", what, message.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const avhmm::Result<avhmm::FapStream> stream = avhmm::parse_fap_text(text, "fuzz.fap");
  if (!stream.ok()) {
    if (stream.message().rfind("fuzz.fap", 0) != 0) fail("a refusal does not name the source", stream.message());
    return 0;
  }
  if (!stream->warnings.empty()) return 0;
  const avhmm::Result<std::string> formatted = avhmm::format_fap_text(*stream);
  if (!formatted.ok()) fail("a stream read without warnings does not format", formatted.message());
  const avhmm::Result<avhmm::FapStream> again = avhmm::parse_fap_text(*formatted, "again.fap");
  if (!again.ok()) fail("formatted text does not read back", again.message());
  const avhmm::Result<std::string> twice = avhmm::format_fap_text(*again);
  if (!twice.ok() || *twice != *formatted) fail("read → format → read → format changed the text", "");
  return 0;
}
