// The FAP stream text format (.fap) read by MPEG-4 players (as Xface's FAPFile reads it):
//   # comment                           optional, anywhere ('#' lines and blank lines skipped;
//                                       CRLF line ends and a UTF-8 byte-order mark are accepted)
//   2.1 NAME FRAMERATE NFRAMES          header (format version 2.1)
//   f1 f2 … f68                         per frame: a mask of 68 0/1 flags (FAP 1..68)
//   FRAME v_a v_b …                     the frame number, then the present FAPs' values
// Values are integers in FAPU. FAP 1 (viseme) carries 4 numbers (select1, select2, blend,
// def) and FAP 2 (expression) 6 (select1, intensity1, select2, intensity2, init_face,
// def) in their slots. Unverified against the standard's own text; docs/fap-format.md.
//
// Reading is strict about structure and lenient about values: a malformed header or mask,
// a value line whose count differs from its mask, a token that is not a finite number, or
// a frame number that does not increase is an error naming SOURCE:LINE; a value outside
// the recommended range (fap_table.h, and the FAP 1/2 field ranges below) or a fractional
// value (rounded, as files written by float-valued players hold) is kept and counted in
// FapStream::warnings. Writing is strict: every value must be in range.
//
// Strings in, strings out: file I/O belongs to the callers (CLI, page).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_table.h"

namespace avhmm {

// FAP 1: a blend of two of the standard's visemes (1..14; 0 = none).
struct FapViseme {
  int select1 = 0;  // first viseme, 0..14
  int select2 = 0;  // second viseme, 0..14
  int blend = 0;    // 0..63, the blend factor between select1 and select2
  int def = 0;      // 0/1, viseme_def flag
  bool operator==(const FapViseme& o) const {
    return select1 == o.select1 && select2 == o.select2 && blend == o.blend && def == o.def;
  }
};

// FAP 2: up to two of the standard's expressions (1 joy, 2 sadness, 3 anger, 4 fear,
// 5 disgust, 6 surprise; 0 = none) with intensities.
struct FapExpression {
  int select1 = 0;     // 0..6
  int intensity1 = 0;  // 0..63
  int select2 = 0;     // 0..6
  int intensity2 = 0;  // 0..63
  int init_face = 0;   // 0/1
  int def = 0;         // 0/1, expression_def flag
  bool operator==(const FapExpression& o) const {
    return select1 == o.select1 && intensity1 == o.intensity1 && select2 == o.select2 &&
           intensity2 == o.intensity2 && init_face == o.init_face && def == o.def;
  }
};

// One field of FAP 1 or 2 as written on a value line, with its recommended range.
struct FapFieldInfo {
  const char* name;  // "viseme_blend", "expression_intensity1", …
  int min_value;
  int max_value;
};
// FAP 1's four fields (viseme_select1, viseme_select2, viseme_blend, viseme_def) and
// FAP 2's six (expression_select1 … expression_def), in file order.
const std::array<FapFieldInfo, 4>& viseme_fields();
const std::array<FapFieldInfo, 6>& expression_fields();

struct FapFrame {
  int number = 0;                          // the frame number written on the value line
  std::array<bool, kNumFaps> present{};    // present[id − 1]
  std::array<int, kNumFaps> value{};       // value[id − 1], in FAPU (0 when absent; FAPs 1, 2 below)
  FapViseme viseme;                        // FAP 1's fields, when present[0]
  FapExpression expression;                // FAP 2's fields, when present[1]
};

// A value the reader kept although it is outside the recommended range or not an integer:
// one entry per FAP field and kind, counting every such value in the file.
struct FapValueWarning {
  enum class Kind { kOutOfRange, kRounded };
  int fap_id = 0;            // 1..68
  std::string field;         // the FAP's name ("open_jaw"), or FAP 1/2's field ("viseme_blend")
  Kind kind = Kind::kOutOfRange;
  int count = 0;             // how many values of this field in the file
  std::string first_at;      // "SOURCE:LINE" of the first
  std::string first_value;   // the first one as written
  int min_value = 0;         // the recommended range (kOutOfRange)
  int max_value = 0;
};

// "FAP 3 open_jaw: 12 values outside [0, 1080] (first -5 at joy.fap:159)".
std::string describe_fap_warning(const FapValueWarning& warning);

struct FapStream {
  std::string name = "avhmm";   // one word (no spaces)
  double frame_rate_hz = 25;
  std::vector<FapFrame> frames;
  // Filled by parse_fap_text in (FAP id, field, kind) order; ignored by format_fap_text.
  std::vector<FapValueWarning> warnings;
};

// Parses .fap text; `source` (e.g. the file name) starts every error message, which also
// names the line and the field: a bad header, a mask that is not 68 flags of 0/1, a value
// line whose count differs from the mask, a token that is not a finite number, a frame
// number that does not increase, or a frame count differing from the header. Values out
// of range are kept and reported in the result's `warnings`.
Result<FapStream> parse_fap_text(const std::string& text, const std::string& source);

// Formats a stream; fails on a value out of range (FAPs 1 and 2 included) or a name with
// white space. The output is what Xface's loader reads.
Result<std::string> format_fap_text(const FapStream& stream);

// Checks one stream's values against the recommended ranges and its frame order (what the
// writer enforces).
Status validate_fap_stream(const FapStream& stream);

}  // namespace avhmm
