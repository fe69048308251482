// Checked reads of JSON fields, for every JSON file avhmm reads (the model file, the FAP
// mapping, the tools' corpus.json and basis files): every accessor returns a Result whose
// message names the field by its dotted path ("hmm.states is missing"). The core is built
// without exceptions and nlohmann::json aborts on a type error under JSON_NOEXCEPTION, so
// nothing here calls .at(), .get<T>() on an unchecked type, or anything else that throws.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"

namespace avhmm::model_json {

using Json = nlohmann::json;

// "hmm" + "states" → "hmm.states"; an empty parent gives just the key.
std::string join_path(std::string_view parent, std::string_view key);

// Fails unless `value` is a JSON object.
Status expect_object(const Json& value, std::string_view path);

// The member `key` of `object` (which must be an object), or an error naming the field.
Result<const Json*> member(const Json& object, std::string_view parent, std::string_view key);

// An integer in [min, max]; rejects floats (4.0), booleans and out-of-range values.
Result<std::int64_t> read_int(const Json& object, std::string_view parent, std::string_view key,
                              std::int64_t min, std::int64_t max);
// Any non-negative integer that fits in 64 bits (seeds).
Result<std::uint64_t> read_uint64(const Json& object, std::string_view parent, std::string_view key);
// A finite number (integer or float).
Result<double> read_number(const Json& object, std::string_view parent, std::string_view key);
Result<bool> read_bool(const Json& object, std::string_view parent, std::string_view key);
Result<std::string> read_string(const Json& object, std::string_view parent, std::string_view key);
// An array of strings of any length (mark names).
Result<std::vector<std::string>> read_string_array(const Json& object, std::string_view parent,
                                                   std::string_view key);

}  // namespace avhmm::model_json
