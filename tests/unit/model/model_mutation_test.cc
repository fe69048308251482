// Random damage to a valid model file never crashes the loader, never reads out of bounds
// (the fuzz target, tests/fuzz/, does the same under ASan for longer), and whatever loads
// is a valid model. Three kinds of damage: bytes of the JSON text, bytes of the blob, and
// JSON values replaced by values of other types and sizes.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "avhmm/model/model.h"
#include "random_model.h"

namespace avhmm {
namespace {

using Json = nlohmann::json;

struct Outcome {
  int loaded = 0;
  int rejected = 0;
};

void check(const std::string& json, const std::string& blob, Outcome& outcome) {
  const Result<Model> r = load_model(json, blob);
  if (r.ok()) {
    ++outcome.loaded;
    EXPECT_TRUE(validate_model(*r).ok());
  } else {
    ++outcome.rejected;
    EXPECT_FALSE(r.message().empty());
  }
}

// Every JSON value in the document, depth first, so one can be picked at random.
void collect(Json& value, std::vector<Json*>& out) {
  out.push_back(&value);
  if (value.is_structured())
    for (auto& child : value) collect(child, out);
}

Json random_value(std::mt19937_64& rng) {
  switch (rng() % 9) {
    case 0: return nullptr;
    case 1: return static_cast<std::int64_t>(rng() % 20) - 2;
    case 2: return static_cast<std::uint64_t>(rng());
    case 3: return 1e308 * 10;  // inf: what the parser makes of 1e999
    case 4: return 0.5;
    case 5: return "x";
    case 6: return Json::array({3, 2});
    case 7: return Json::object();
    default: return static_cast<std::int64_t>(-1) * static_cast<std::int64_t>(rng() % 1000000007);
  }
}

class Mutations : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(Mutations, NeverCrash) {
  const Result<SerializedModel> file = serialize_model(test::random_model(GetParam(), 3, 2, 3, 0, 2, 11));
  ASSERT_TRUE(file.ok());
  std::mt19937_64 rng(2026);
  Outcome outcome;
  for (int i = 0; i < 1500; ++i) {
    std::string json = file->json;
    std::string blob = file->blob;
    switch (i % 4) {
      case 0:  // flip a few bytes of the JSON text
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k) json[rng() % json.size()] = static_cast<char>(rng());
        break;
      case 1:  // overwrite bytes of the blob (NaNs, negative variances, broken sums)
        for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) blob[rng() % blob.size()] = static_cast<char>(rng());
        break;
      case 2:  // truncate either part
        if (rng() % 2) json.resize(rng() % json.size()); else blob.resize(rng() % blob.size());
        break;
      default: {  // replace a JSON value by another of a random type
        Json doc = Json::parse(json);
        std::vector<Json*> values;
        collect(doc, values);
        *values[rng() % values.size()] = random_value(rng);
        json = doc.dump();
      }
    }
    check(json, blob, outcome);
  }
  // Most damage must be caught; some (a flipped digit of the corpus name) is harmless.
  EXPECT_GT(outcome.rejected, 1000);
  EXPECT_GT(outcome.loaded, 0);
}

INSTANTIATE_TEST_SUITE_P(Covariance, Mutations, ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) { return info.param == CovarianceType::kFull ? "Full" : "Diagonal"; });

}  // namespace
}  // namespace avhmm
