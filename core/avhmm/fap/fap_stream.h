// The FAP stream text format (.fap) read by MPEG-4 players (as Xface's FAPFile reads it):
//   2.1 NAME FRAMERATE NFRAMES          header (format version 2.1)
//   f1 f2 … f68                         per frame: a mask of 68 0/1 flags (FAP 1..68)
//   FRAME v_a v_b …                     the frame number, then the present FAPs' values
// Values are integers in FAPU. FAP 1 (viseme) carries 4 numbers (select1, select2, blend,
// def) and FAP 2 (expression) 6 (select1, intensity1, select2, intensity2, init_face,
// def) in their slots; they are kept but not interpreted. Lines starting with '#' and
// blank lines are skipped. Unverified against the standard's own text.
//
// Strings in, strings out: file I/O belongs to the callers (CLI, page).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_table.h"

namespace avhmm {

struct FapFrame {
  int number = 0;                          // the frame number written on the value line
  std::array<bool, kNumFaps> present{};    // present[id − 1]
  std::array<int, kNumFaps> value{};       // value[id − 1], in FAPU (0 when absent)
  std::array<int, 4> viseme{};             // FAP 1's fields, when present[0]
  std::array<int, 6> expression{};         // FAP 2's fields, when present[1]
};

struct FapStream {
  std::string name = "avhmm";   // one word (no spaces)
  double frame_rate_hz = 25;
  std::vector<FapFrame> frames;
};

// Parses .fap text; `source` (e.g. the file name) starts every error message, which also
// names the line: a bad header, a mask that is not 68 flags of 0/1, a value line whose
// count differs from the mask, a frame number out of order, a value of a supported FAP
// outside the standard's range (fap_table.h), or a frame count differing from the header.
Result<FapStream> parse_fap_text(const std::string& text, const std::string& source);

// Formats a stream; fails on a value out of range or a name with white space.
Result<std::string> format_fap_text(const FapStream& stream);

// Checks one stream's values against the standard's ranges (what both of the above use).
Status validate_fap_stream(const FapStream& stream);

}  // namespace avhmm
