// MfccOptions' field table (MfccOptions::Fields, common/option_fields.h) against what does
// not come from it: the model format's specification (models/FORMAT.md lists the stored
// fields), a model file round trip of hand-set values, and validate()'s own range checks.
// The other front ends (CLI flags, wasm options, TypeScript types) are held to the same
// table by tests/wasm/option_fields.test.mjs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/model/model.h"
#include "model/random_model.h"

namespace avhmm {
namespace {

std::vector<std::string> stored_field_names() {
  std::vector<std::string> names;
  const MfccOptions defaults;
  MfccOptions::Fields(defaults, [&](const FieldInfo& f, const auto&) {
    if (f.in_file()) names.push_back(f.name);
  });
  return names;
}

// The address of each field of `o`, in the table's order.
std::vector<const void*> field_addresses(const MfccOptions& o) {
  std::vector<const void*> out;
  MfccOptions::Fields(o, [&](const FieldInfo&, const auto& value) { out.push_back(&value); });
  return out;
}

TEST(MfccFields, TheStoredFieldsAreThoseFormatMdSpecifies) {
  std::ifstream in(std::string(AVHMM_SOURCE_DIR) + "/models/FORMAT.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string spec = text.str();
  const std::size_t row = spec.find("| `mfcc` | object |");
  ASSERT_NE(row, std::string::npos);
  const std::size_t start = spec.find("holds this list to it): ", row);
  const std::size_t end = spec.find('\n', row);
  ASSERT_LT(start, end);
  const std::string list = spec.substr(start, end - start);
  std::vector<std::string> specified;
  const std::regex name("`([a-z][a-z0-9_]*)`");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), name); it != std::sregex_iterator(); ++it)
    specified.push_back((*it)[1]);
  EXPECT_EQ(specified, stored_field_names());
}

TEST(MfccFields, EveryStoredFieldRoundTripsThroughAModelFile) {
  Model model = test::random_model(CovarianceType::kDiagonal, 2, 1, 3, 1, 1, 7);
  MfccOptions& o = model.mfcc;  // every stored field off its default, set by hand
  o.sample_rate_hz = 16000;
  o.frame_rate_hz = 25;
  o.window_length_s = 0.032;
  o.window_type = WindowType::kHann;
  o.fft_length = 1024;
  o.preemphasis = 0.9;
  o.num_mel_bins = 24;
  o.low_freq_hz = 60;
  o.high_freq_hz = 7000;
  o.num_ceps = 3;
  o.include_c0 = false;  // cepstra = 3 is the random model's; true would change its shape
  o.lifter = 22;
  o.use_power = true;
  o.energy_floor = 0.5;
  o.input_scale = 16384;
  o.reference_sample_rate_hz = 16000;
  o.dither = 0.25;
  o.dither_seed = 12345678901ULL;
  ASSERT_TRUE(validate(o).ok()) << validate(o).message();
  Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  Result<Model> loaded = load_model(file->json, file->blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  // Each stored field came back bit for bit, and each differs from its default (include_c0
  // apart, above), so none of them went unwritten.
  const std::vector<const void*> back = field_addresses(loaded->mfcc), defaults = field_addresses(MfccOptions{});
  std::vector<std::string> same_as_default;
  std::size_t i = 0;
  MfccOptions::Fields(o, [&](const FieldInfo& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    const void* b = back[i];
    const void* d = defaults[i];
    ++i;
    if (!f.in_file()) return;
    EXPECT_EQ(std::memcmp(&value, b, sizeof(T)), 0) << f.name;
    if (std::memcmp(&value, d, sizeof(T)) == 0) same_as_default.push_back(f.name);
  });
  EXPECT_EQ(same_as_default, std::vector<std::string>{"include_c0"});
}

TEST(MfccFields, ValidateRefusesValuesOutsideEachFieldsBoundsNamingTheField) {
  int checked = 0;
  const MfccOptions defaults;
  MfccOptions::Fields(defaults, [&](const FieldInfo& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      for (const double bound : {f.min, f.max}) {
        if (!std::isfinite(bound)) continue;
        const double step = std::is_same_v<T, int> ? 1.0 : std::max(1e-6, 1e-6 * std::abs(bound));
        const double outside = bound == f.min ? bound - step : bound + step;
        MfccOptions o;
        MfccOptions::Fields(o, [&](const FieldInfo& g, auto& field) {
          if constexpr (std::is_same_v<std::decay_t<decltype(field)>, T>)
            if (std::string(g.name) == f.name) field = static_cast<T>(outside);
        });
        const Status s = validate(o);
        EXPECT_FALSE(s.ok()) << f.name << " = " << outside;
        EXPECT_NE(s.message().find(f.name), std::string::npos) << f.name << " = " << outside << ": " << s.message();
        ++checked;
      }
    }
  });
  EXPECT_GE(checked, 15);
}

}  // namespace
}  // namespace avhmm
