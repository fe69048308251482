// The CLI11 flags of an options struct with a field table (core/avhmm/common/option_fields.h):
// one flag per field that has one (FieldInfo::flag: by default "--" + its name), with the
// field's help and default, so a field added to the table is a flag of the commands that
// take the struct.
#pragma once

#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "avhmm/common/option_fields.h"

namespace avhmm::cli {

// Adds the flags of `options`' fields to `command`; the parsed values land in `options`,
// which must outlive the parse. A bool field is a switch, an enumeration takes its names.
template <class Options>
void add_field_flags(CLI::App* command, Options& options) {
  Options::Fields(options, [command](const FieldInfo& info, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (!info.has_flag()) return;
    const std::string flag = info.cli_flag();
    if constexpr (std::is_same_v<T, bool>) {
      command->add_flag(flag, value, info.help);
    } else if constexpr (std::is_enum_v<T>) {
      std::vector<std::string> names;
      std::string current;
      for (const auto& c : field_choices(value)) {
        names.push_back(c.name);
        if (c.value == value) current = c.name;
      }
      T* field = &value;
      command
          ->add_option_function<std::string>(
              flag,
              [field](const std::string& name) {
                for (const auto& c : field_choices(*field))
                  if (name == c.name) *field = c.value;
              },
              info.help)
          ->check(CLI::IsMember(names))
          ->default_str(current);
    } else {
      command->add_option(flag, value, info.help)->capture_default_str();
    }
  });
}

}  // namespace avhmm::cli
