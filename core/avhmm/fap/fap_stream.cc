// The .fap text format: a small line-oriented parser that names the line of any error and
// counts the values it keeps although they are out of range, and the strict writer.
#include "avhmm/fap/fap_stream.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <tuple>

namespace avhmm {
namespace {

// Recommended ranges of FAP 1's and FAP 2's fields (ISO/IEC 14496-2 as open players
// document them: 14 visemes, 6 expressions, 6-bit blend and intensities, 1-bit flags).
constexpr std::array<FapFieldInfo, 4> kVisemeFields = {{
    {"viseme_select1", 0, 14}, {"viseme_select2", 0, 14}, {"viseme_blend", 0, 63}, {"viseme_def", 0, 1}}};
constexpr std::array<FapFieldInfo, 6> kExpressionFields = {{
    {"expression_select1", 0, 6}, {"expression_intensity1", 0, 63}, {"expression_select2", 0, 6},
    {"expression_intensity2", 0, 63}, {"init_face", 0, 1}, {"expression_def", 0, 1}}};
constexpr std::array<int FapViseme::*, 4> kVisemeMembers = {
    &FapViseme::select1, &FapViseme::select2, &FapViseme::blend, &FapViseme::def};
constexpr std::array<int FapExpression::*, 6> kExpressionMembers = {
    &FapExpression::select1, &FapExpression::intensity1, &FapExpression::select2,
    &FapExpression::intensity2, &FapExpression::init_face, &FapExpression::def};

// Fields a present FAP occupies on a value line: FAP 1 (viseme) 4, FAP 2 (expression) 6.
int field_count(int id) { return id == 1 ? 4 : id == 2 ? 6 : 1; }

// One number's place on a value line: which FAP field it is, its range, where it goes.
struct Slot {
  int fap_id = 0;
  int field_index = 0;        // 0 for a low-level FAP, the field's index for FAPs 1 and 2
  const char* field = "";     // "open_jaw", "viseme_blend"; "" for a FAP not in the table
  bool ranged = false;        // false: the FAP is not in the table, any value passes
  int min_value = 0, max_value = 0;
  int* out = nullptr;
};

std::vector<Slot> slots_of(FapFrame& frame) {
  std::vector<Slot> slots;
  for (int id = 1; id <= kNumFaps; ++id) {
    if (!frame.present[id - 1]) continue;
    if (id == 1) {
      for (int j = 0; j < 4; ++j) {
        slots.push_back({1, j, kVisemeFields[j].name, true, kVisemeFields[j].min_value, kVisemeFields[j].max_value,
                         &(frame.viseme.*kVisemeMembers[j])});
      }
    } else if (id == 2) {
      for (int j = 0; j < 6; ++j) {
        slots.push_back({2, j, kExpressionFields[j].name, true, kExpressionFields[j].min_value,
                         kExpressionFields[j].max_value, &(frame.expression.*kExpressionMembers[j])});
      }
    } else if (const FapInfo* fap = find_fap(id)) {
      slots.push_back({id, 0, fap->name, true, fap->min_value, fap->max_value, &frame.value[id - 1]});
    } else {
      slots.push_back({id, 0, "", false, 0, 0, &frame.value[id - 1]});
    }
  }
  return slots;
}

std::string slot_label(const Slot& slot) {
  return "FAP " + std::to_string(slot.fap_id) + (*slot.field ? std::string(" ") + slot.field : "");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  std::string token;
  while (in >> token) tokens.push_back(token);
  return tokens;
}

bool parse_int(const std::string& token, long* out) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (errno != 0 || end == token.c_str() || *end != '\0' || v < -2147483647L || v > 2147483647L) return false;
  *out = v;
  return true;
}

Status range_error(const std::string& where, const std::string& label, int v, int lo, int hi) {
  return Status::Error(where + label + " = " + std::to_string(v) + " is outside the standard's range [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Status check_frame(FapFrame frame, const std::string& where) {
  for (const Slot& slot : slots_of(frame)) {
    if (slot.ranged && (*slot.out < slot.min_value || *slot.out > slot.max_value)) {
      return range_error(where, slot_label(slot), *slot.out, slot.min_value, slot.max_value);
    }
  }
  return Status::Ok();
}

// The warnings of one parse, one per (FAP id, field, kind), in that order.
class WarningCounter {
 public:
  void add(const Slot& slot, FapValueWarning::Kind kind, const std::string& at, const std::string& token) {
    FapValueWarning& w = warnings_[{slot.fap_id, slot.field_index, static_cast<int>(kind)}];
    if (w.count++ > 0) return;
    w.fap_id = slot.fap_id;
    w.field = slot.field;
    w.kind = kind;
    w.first_at = at;
    w.first_value = token;
    w.min_value = slot.min_value;
    w.max_value = slot.max_value;
  }
  std::vector<FapValueWarning> list() const {
    std::vector<FapValueWarning> out;
    for (const auto& [key, w] : warnings_) out.push_back(w);
    return out;
  }

 private:
  std::map<std::tuple<int, int, int>, FapValueWarning> warnings_;
};

// Reads one value token into its slot: an error for a non-number, a non-finite number or
// one beyond int; a warning for a fraction (rounded) or a value out of range (kept).
Status read_value(const std::string& token, const Slot& slot, const std::string& where, const std::string& at,
                  WarningCounter* warnings) {
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0') {
    return Status::Error(where + "\"" + token + "\" is not a number (" + slot_label(slot) + ", expected an integer)");
  }
  if (!std::isfinite(v)) {
    return Status::Error(where + "\"" + token + "\" is not a finite number (" + slot_label(slot) + ", expected an integer)");
  }
  const double rounded = std::round(v);
  if (std::fabs(rounded) > INT_MAX) {
    return Status::Error(where + "\"" + token + "\" is too large (" + slot_label(slot) + ", expected an integer within ±" +
                         std::to_string(INT_MAX) + ")");
  }
  if (rounded != v) warnings->add(slot, FapValueWarning::Kind::kRounded, at, token);
  *slot.out = static_cast<int>(rounded);
  if (slot.ranged && (*slot.out < slot.min_value || *slot.out > slot.max_value)) {
    warnings->add(slot, FapValueWarning::Kind::kOutOfRange, at, token);
  }
  return Status::Ok();
}

}  // namespace

const std::array<FapFieldInfo, 4>& viseme_fields() { return kVisemeFields; }
const std::array<FapFieldInfo, 6>& expression_fields() { return kExpressionFields; }

std::string describe_fap_warning(const FapValueWarning& w) {
  std::string out = "FAP " + std::to_string(w.fap_id) + (w.field.empty() ? "" : " " + w.field) + ": " +
                    std::to_string(w.count) + (w.count == 1 ? " value " : " values ");
  if (w.kind == FapValueWarning::Kind::kOutOfRange) {
    out += "outside [" + std::to_string(w.min_value) + ", " + std::to_string(w.max_value) + "], kept";
  } else {
    out += w.count == 1 ? "not an integer, rounded" : "not integers, rounded";
  }
  return out + " (first " + w.first_value + " at " + w.first_at + ")";
}

Status validate_fap_stream(const FapStream& stream) {
  for (size_t i = 0; i < stream.frames.size(); ++i) {
    AVHMM_RETURN_IF_ERROR(check_frame(stream.frames[i], "fap: frame " + std::to_string(stream.frames[i].number) + ": "));
    if (i > 0 && stream.frames[i].number <= stream.frames[i - 1].number) {
      return Status::Error("fap: frame numbers must increase, got " + std::to_string(stream.frames[i - 1].number) +
                           " then " + std::to_string(stream.frames[i].number));
    }
  }
  return Status::Ok();
}

Result<FapStream> parse_fap_text(const std::string& text, const std::string& source) {
  // A UTF-8 byte-order mark, as some Windows editors write, is not part of the header.
  const bool bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0;
  std::istringstream in(bom ? text.substr(3) : text);
  std::string line;
  int line_number = 0;
  // The next line that is neither blank nor a comment, split into tokens.
  auto next = [&](std::vector<std::string>* tokens) {
    while (std::getline(in, line)) {
      ++line_number;
      const size_t first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      *tokens = split(line);
      return true;
    }
    return false;
  };
  auto at = [&]() { return source + ":" + std::to_string(line_number); };
  auto where = [&]() { return at() + ": "; };

  std::vector<std::string> tokens;
  if (!next(&tokens)) return Status::Error(source + ": empty, expected the header \"2.1 NAME FRAMERATE NFRAMES\"");
  if (tokens.size() != 4 || tokens[0] != "2.1") {
    return Status::Error(where() + "expected the header \"2.1 NAME FRAMERATE NFRAMES\", got \"" + line + "\"");
  }
  FapStream stream;
  stream.name = tokens[1];
  char* end = nullptr;
  stream.frame_rate_hz = std::strtod(tokens[2].c_str(), &end);
  if (*end != '\0' || !(stream.frame_rate_hz > 0) || !std::isfinite(stream.frame_rate_hz)) {
    return Status::Error(where() + "frame rate \"" + tokens[2] + "\" is not a positive number");
  }
  long num_frames = 0;
  if (!parse_int(tokens[3], &num_frames) || num_frames < 0) {
    return Status::Error(where() + "frame count \"" + tokens[3] + "\" is not a non-negative integer");
  }

  WarningCounter warnings;
  while (next(&tokens)) {
    FapFrame frame;
    if (tokens.size() != kNumFaps) {
      return Status::Error(where() + "mask of frame " + std::to_string(stream.frames.size()) + " has " +
                           std::to_string(tokens.size()) + " flags, expected " + std::to_string(kNumFaps));
    }
    size_t fields = 1;
    for (int i = 0; i < kNumFaps; ++i) {
      if (tokens[i] != "0" && tokens[i] != "1") {
        return Status::Error(where() + "mask flag " + std::to_string(i + 1) + " is \"" + tokens[i] + "\", expected 0 or 1");
      }
      frame.present[i] = tokens[i] == "1";
      if (frame.present[i]) fields += field_count(i + 1);
    }
    const int mask_line = line_number;
    if (!next(&tokens)) {
      return Status::Error(source + ":" + std::to_string(mask_line) + ": mask without a value line");
    }
    if (tokens.size() != fields) {
      return Status::Error(where() + "value line has " + std::to_string(tokens.size()) + " numbers, the mask on line " +
                           std::to_string(mask_line) + " asks for " + std::to_string(fields) +
                           " (frame number + values; FAP 1 takes 4, FAP 2 takes 6)");
    }
    long number = 0;
    if (!parse_int(tokens[0], &number)) {
      return Status::Error(where() + "frame number \"" + tokens[0] + "\" is not an integer");
    }
    frame.number = static_cast<int>(number);
    if (!stream.frames.empty() && frame.number <= stream.frames.back().number) {
      return Status::Error(where() + "frame number " + std::to_string(frame.number) + " does not follow " +
                           std::to_string(stream.frames.back().number) + " (frame numbers must increase)");
    }
    const std::vector<Slot> slots = slots_of(frame);
    for (size_t k = 0; k < slots.size(); ++k) {
      AVHMM_RETURN_IF_ERROR(read_value(tokens[k + 1], slots[k], where(), at(), &warnings));
    }
    stream.frames.push_back(frame);
  }
  if (static_cast<long>(stream.frames.size()) != num_frames) {
    return Status::Error(source + ": the header announces " + std::to_string(num_frames) + " frames, the file has " +
                         std::to_string(stream.frames.size()));
  }
  stream.warnings = warnings.list();
  return stream;
}

Result<std::string> format_fap_text(const FapStream& stream) {
  if (stream.name.empty() || stream.name.find_first_of(" \t\r\n") != std::string::npos) {
    return Status::Error("fap: stream name \"" + stream.name + "\" must be one word");
  }
  if (!(stream.frame_rate_hz > 0) || !std::isfinite(stream.frame_rate_hz)) return Status::Error("fap: frame rate must be positive");
  AVHMM_RETURN_IF_ERROR(validate_fap_stream(stream));
  std::string out;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", stream.frame_rate_hz);
  out += "2.1 " + stream.name + " " + buffer + " " + std::to_string(stream.frames.size()) + "\n";
  for (const FapFrame& frame : stream.frames) {
    for (int i = 0; i < kNumFaps; ++i) {
      out += frame.present[i] ? '1' : '0';
      out += i + 1 < kNumFaps ? ' ' : '\n';
    }
    out += std::to_string(frame.number);
    FapFrame copy = frame;
    for (const Slot& slot : slots_of(copy)) out += " " + std::to_string(*slot.out);
    out += '\n';
  }
  return out;
}

}  // namespace avhmm
