// Reading the fields of a plain JS object (options, corpora, takes) into C++ values: the one
// reader every binding uses, so that a wrong value gets the same message everywhere, naming
// the field: "<where><key> must be an integer >= 0, got -1".
//
//   const JsFields f(options, "engine: option ");
//   AVHMM_RETURN_IF_ERROR(f.only({"lag", "history", "iterations"}));   // a misspelt key throws
//   AVHMM_RETURN_IF_ERROR(f.integer("lag", &o.lag_frames, 0));          // absent: unchanged
//
// Absent (undefined or null) fields leave the value as it was: the caller starts from the
// core's defaults. An options struct with a field table (common/option_fields.h) is read
// whole by read_option_fields, and described to JS by option_fields_to_js.
#pragma once

#include <emscripten/val.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "avhmm/common/option_fields.h"
#include "avhmm/common/result.h"

namespace avhmm::wasm {

inline std::string js_type_of(const emscripten::val& v) { return v.typeOf().as<std::string>(); }

inline std::vector<std::string> js_keys_of(const emscripten::val& object) {
  return emscripten::vecFromJSArray<std::string>(emscripten::val::global("Object").call<emscripten::val>("keys", object));
}

// "%g" of a bound or value for a message.
inline std::string js_number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

class JsFields {
 public:
  // where: the prefix of every message, e.g. "engine: option " or "utterance s1: ".
  JsFields(const emscripten::val& object, std::string where) : object_(object), where_(std::move(where)) {}

  // Ok for an object and for undefined/null (no fields); else "<what> must be an object".
  static Status expect_object(const emscripten::val& js, const std::string& what) {
    if (js.isUndefined() || js.isNull() || js_type_of(js) == "object") return Status::Ok();
    return Status::Error(what + " must be an object");
  }

  bool present() const { return !object_.isUndefined() && !object_.isNull(); }
  bool has(const std::string& key) const {
    return present() && !object_[key].isUndefined() && !object_[key].isNull();
  }
  emscripten::val get(const std::string& key) const { return object_[key]; }
  std::string at(const std::string& key) const { return where_ + key; }

  // Every key of the object is one of `known`; else "<where>'key' is unknown".
  Status only(const std::vector<std::string>& known) const {
    if (!present()) return Status::Ok();
    for (const std::string& key : js_keys_of(object_)) {
      bool found = false;
      for (const std::string& k : known) found = found || k == key;
      if (!found) return Status::Error(where_ + "'" + key + "' is unknown");
    }
    return Status::Ok();
  }

  // A finite number in [lo, hi].
  Status number(const std::string& key, double* out, double lo = -std::numeric_limits<double>::infinity(),
                double hi = std::numeric_limits<double>::infinity()) const {
    if (!has(key)) return Status::Ok();
    const emscripten::val v = object_[key];
    if (!v.isNumber() || !std::isfinite(v.as<double>())) return Status::Error(at(key) + " must be a finite number");
    const double d = v.as<double>();
    if (d < lo || d > hi) return Status::Error(at(key) + " must be a number" + range(lo, hi) + ", got " + js_number_text(d));
    *out = d;
    return Status::Ok();
  }

  // An integer in [lo, hi] (by default any that an int holds with room: |x| <= 1e9).
  Status integer(const std::string& key, int* out, double lo = -1e9, double hi = 1e9) const {
    if (!has(key)) return Status::Ok();
    const emscripten::val v = object_[key];
    const double d = v.isNumber() ? v.as<double>() : std::numeric_limits<double>::quiet_NaN();
    if (!(d == std::floor(d)) || std::abs(d) > 1e9) return Status::Error(at(key) + " must be an integer");
    if (d < lo || d > hi) return Status::Error(at(key) + " must be an integer" + range(lo, hi) + ", got " + js_number_text(d));
    *out = static_cast<int>(d);
    return Status::Ok();
  }

  // A non-negative integer that a double holds exactly (seeds).
  Status unsigned_integer(const std::string& key, std::uint64_t* out) const {
    if (!has(key)) return Status::Ok();
    const emscripten::val v = object_[key];
    const double d = v.isNumber() ? v.as<double>() : -1;
    if (!(d >= 0) || d != std::floor(d) || d > 9007199254740992.0)
      return Status::Error(at(key) + " must be a non-negative integer");
    *out = static_cast<std::uint64_t>(d);
    return Status::Ok();
  }

  Status boolean(const std::string& key, bool* out) const {
    if (!has(key)) return Status::Ok();
    if (js_type_of(object_[key]) != "boolean") return Status::Error(at(key) + " must be true or false");
    *out = object_[key].as<bool>();
    return Status::Ok();
  }

  Status string(const std::string& key, std::string* out) const {
    if (!has(key)) return Status::Ok();
    if (!object_[key].isString()) return Status::Error(at(key) + " must be a string");
    *out = object_[key].as<std::string>();
    return Status::Ok();
  }

  // One of `names`, as its index.
  Status choice(const std::string& key, const std::vector<std::string>& names, int* index) const {
    if (!has(key)) return Status::Ok();
    const emscripten::val v = object_[key];
    const std::string name = v.isString() ? v.as<std::string>() : "";
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) {
        *index = static_cast<int>(i);
        return Status::Ok();
      }
    }
    std::string expected;
    for (size_t i = 0; i < names.size(); ++i) expected += (i == 0 ? "'" : i + 1 == names.size() ? " or '" : ", '") + names[i] + "'";
    return Status::Error(at(key) + " must be " + expected);
  }

  Status strings(const std::string& key, std::vector<std::string>* out) const {
    if (!has(key)) return Status::Ok();
    if (!object_[key].isArray()) return Status::Error(at(key) + " must be an array of strings");
    out->clear();
    for (const emscripten::val& v : emscripten::vecFromJSArray<emscripten::val>(object_[key])) {
      if (!v.isString()) return Status::Error(at(key) + " must be an array of strings");
      out->push_back(v.as<std::string>());
    }
    return Status::Ok();
  }

  // An Array or Float64Array of numbers.
  Status numbers(const std::string& key, std::vector<double>* out) const {
    if (!has(key)) return Status::Ok();
    const emscripten::val v = object_[key];
    if (!v.isArray() && !v.instanceof(emscripten::val::global("Float64Array")))
      return Status::Error(at(key) + " must be an array of numbers");
    out->assign(v["length"].as<size_t>(), 0.0);
    for (size_t i = 0; i < out->size(); ++i) {
      const emscripten::val x = v[i];
      if (!x.isNumber()) return Status::Error(at(key) + "[" + std::to_string(i) + "] must be a number");
      (*out)[i] = x.as<double>();
    }
    return Status::Ok();
  }

 private:
  static std::string range(double lo, double hi) {
    const bool low = std::isfinite(lo) && lo > -1e9, high = std::isfinite(hi) && hi < 1e9;
    if (low && high) return " in " + js_number_text(lo) + ".." + js_number_text(hi);
    if (low) return " >= " + js_number_text(lo);
    if (high) return " <= " + js_number_text(hi);
    return "";
  }

  emscripten::val object_;
  std::string where_;
};

// The JS keys of the fields of Options that JS reads (FieldInfo::in_js): camelCase of the names.
template <class Options>
std::vector<std::string> js_option_keys() {
  std::vector<std::string> keys;
  Options defaults;
  Options::Fields(defaults, [&](const FieldInfo& info, const auto&) {
    if (info.in_js()) keys.push_back(camel_case_field(info.name));
  });
  return keys;
}

namespace js_fields_detail {

inline Status read(const JsFields& f, const std::string& key, double& v) { return f.number(key, &v); }
inline Status read(const JsFields& f, const std::string& key, int& v) { return f.integer(key, &v); }
inline Status read(const JsFields& f, const std::string& key, bool& v) { return f.boolean(key, &v); }
inline Status read(const JsFields& f, const std::string& key, std::uint64_t& v) { return f.unsigned_integer(key, &v); }
template <class Enum, class = std::enable_if_t<std::is_enum_v<Enum>>>
Status read(const JsFields& f, const std::string& key, Enum& v) {
  std::vector<std::string> names;
  for (const auto& c : field_choices(v)) names.push_back(c.name);
  int index = -1;
  AVHMM_RETURN_IF_ERROR(f.choice(key, names, &index));
  if (index >= 0) v = field_choices(v)[static_cast<size_t>(index)].value;
  return Status::Ok();
}

inline const char* type_name(double) { return "number"; }
inline const char* type_name(int) { return "integer"; }
inline const char* type_name(bool) { return "boolean"; }
inline const char* type_name(std::uint64_t) { return "unsigned"; }

}  // namespace js_fields_detail

// Reads every JS field of `options` present in `f` (by type: number, integer, boolean,
// unsigned integer, one of an enumeration's names); the first bad one is the error.
template <class Options>
Status read_option_fields(const JsFields& f, Options& options) {
  Status status = Status::Ok();
  Options::Fields(options, [&](const FieldInfo& info, auto& value) {
    if (status.ok() && info.in_js()) status = js_fields_detail::read(f, camel_case_field(info.name), value);
  });
  return status;
}

// Reads the field of `options` whose JS name is `key`, if the table has one that JS reads;
// *found says whether it did.
template <class Options>
Status read_option_field(const JsFields& f, const std::string& key, Options& options, bool* found) {
  Status status = Status::Ok();
  *found = false;
  Options::Fields(options, [&](const FieldInfo& info, auto& value) {
    if (*found || !info.in_js() || camel_case_field(info.name) != key) return;
    *found = true;
    status = js_fields_detail::read(f, key, value);
  });
  return status;
}

// {camelCase name: value} of every JS field of `options`, in the table's order (enumerations
// by name).
template <class Options>
emscripten::val option_values_to_js(const Options& options) {
  emscripten::val out = emscripten::val::object();
  Options::Fields(options, [&](const FieldInfo& info, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (!info.in_js()) return;
    if constexpr (std::is_enum_v<T>) out.set(camel_case_field(info.name), std::string(choice_name(value)));
    else if constexpr (std::is_same_v<T, bool>) out.set(camel_case_field(info.name), value);
    else out.set(camel_case_field(info.name), static_cast<double>(value));
  });
  return out;
}

// The field table of Options as JS: [{name, js, type ('number' | 'integer' | 'boolean' |
// 'unsigned' | 'choice'), choices?, unit, help, min?, max?, flag (the CLI's; null: none), inFile,
// inJs, default}], defaults those of a default-constructed Options.
template <class Options>
emscripten::val option_fields_to_js() {
  emscripten::val out = emscripten::val::array();
  const Options defaults;
  Options::Fields(defaults, [&](const FieldInfo& info, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    emscripten::val e = emscripten::val::object();
    e.set("name", std::string(info.name));
    e.set("js", camel_case_field(info.name));
    if constexpr (std::is_enum_v<T>) {
      e.set("type", std::string("choice"));
      emscripten::val choices = emscripten::val::array();
      std::string current;
      for (const auto& c : field_choices(value)) {
        choices.call<void>("push", std::string(c.name));
        if (c.value == value) current = c.name;
      }
      e.set("choices", choices);
      e.set("default", current);
    } else {
      e.set("type", std::string(js_fields_detail::type_name(value)));
      e.set("default", static_cast<double>(value));
      if constexpr (std::is_same_v<T, bool>) e.set("default", value);
    }
    e.set("unit", std::string(info.unit));
    e.set("help", std::string(info.help));
    if (std::isfinite(info.min)) e.set("min", info.min);
    if (std::isfinite(info.max)) e.set("max", info.max);
    e.set("flag", info.has_flag() ? emscripten::val(info.cli_flag()) : emscripten::val::null());
    e.set("inFile", info.in_file());
    e.set("inJs", info.in_js());
    out.call<void>("push", e);
  });
  return out;
}

}  // namespace avhmm::wasm
