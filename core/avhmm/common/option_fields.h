// One definition of each options field, in the style of Kaldi's Register(): an options
// struct lists its fields once, in a static `Fields(self, visitor)` that calls
//   visitor(FieldInfo{name, unit, help, …}, self.field)
// per field, in order. Every front end walks that list instead of spelling the fields again:
// the CLI's flags (tools/avhmm/option_flags.h), the wasm reader of JS options
// (wasm/js_fields.h, names in camelCase), the file section that stores the struct (the model
// file's frontend.mfcc: model/frontend_section.cc; a saved take's options: import_session.cc),
// and the tests that hold the TypeScript types to it. A field's default is its value in a
// default-constructed struct. `self` is the struct, const for visitors that only read it.
//
// A visitor is any callable with an overload per field type it meets: double, int, bool,
// std::uint64_t, and enumerations, whose names come from field_choices(Enum) (found by
// argument-dependent lookup: an array of {name, value}).
#pragma once

#include <cctype>
#include <limits>
#include <string>
#include <string_view>

namespace avhmm {

// Where a field appears besides the struct (the CLI flag is FieldInfo::flag). A new field is
// everywhere unless its FieldInfo says otherwise.
enum FieldUse : unsigned {
  kInFile = 1u << 0,  // stored where the struct is stored (the model file's section, a session's options)
  kInJs = 1u << 1,         // read from JS options (camelCase of the name)
  kEverywhere = kInFile | kInJs,
};

struct FieldInfo {
  const char* name;  // snake_case, units in the name, as the model file spells it: "high_freq_hz"
  const char* unit;  // "Hz", "s", "" …
  const char* help;  // one line, for --help and the types' comments
  // The plain range the struct's validate() accepts (its message is the authority; checks
  // that involve other fields are there alone). ±inf: unbounded.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  // The `avhmm` flag ("--high-freq"; a bool field is a switch): nullptr for the name's own,
  // "--" + the name with dashes ("--energy-floor"), kNoFlag for none.
  const char* flag = nullptr;
  unsigned use = kEverywhere;

  bool in_file() const { return (use & kInFile) != 0; }
  bool in_js() const { return (use & kInJs) != 0; }
  bool has_flag() const { return !flag || *flag != '\0'; }
  std::string cli_flag() const {
    if (flag) return flag;
    std::string out = "--";
    for (const char* c = name; *c; ++c) out += *c == '_' ? '-' : *c;
    return out;
  }
};

// FieldInfo::flag of a field that is no flag (e.g. the input's sample rate, read from the file).
inline constexpr char kNoFlag[] = "";

// An enumeration's spelling in files, flags and JS.
template <class Enum>
struct FieldChoice {
  const char* name;
  Enum value;
};

// The name of an enumeration's value (field_choices(value), found by argument-dependent
// lookup), or "" for a value without one.
template <class Enum>
const char* choice_name(Enum value) {
  for (const auto& c : field_choices(value))
    if (c.value == value) return c.name;
  return "";
}

// "\"hamming\" or \"hann\"": an enumeration's names for a message, each in `quote`.
template <class Enum>
std::string choice_list(Enum value, const char* quote) {
  const auto& choices = field_choices(value);
  std::string out;
  for (size_t i = 0; i < choices.size(); ++i) {
    out += i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ";
    out += std::string(quote) + choices[i].name + quote;
  }
  return out;
}

// "high_freq_hz" → "highFreqHz", "include_c0" → "includeC0": the JS spelling of a field.
inline std::string camel_case_field(std::string_view name) {
  std::string out;
  bool upper = false;
  for (const char c : name) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  return out;
}

}  // namespace avhmm
