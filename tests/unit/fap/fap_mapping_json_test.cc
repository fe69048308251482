// The FapMapping's JSON form: round trip, and bad sections named by field.
#include <gtest/gtest.h>

#include <cmath>

#include "avhmm/fap/fap_compute.h"
#include "avhmm/fap/fap_mapping_json.h"

namespace avhmm {
namespace {

FapMapping sample_mapping() {
  const std::vector<std::string> names = {"lip_corner_right", "lip_corner_left", "upper_lip_outer_mid",
                                          "lower_lip_outer_mid", "chin", "nose_base", "upper_lip_inner_mid"};
  Eigen::VectorXd f(14);
  f << -25, 26, 0, 0, 0, 0, 0,   -24, -24, -18, -30, -60, 0, -21;  // already MPEG-4 axes (y up)
  Result<FapMapping> mapping = make_fap_mapping(names, 2, AxisMap::mpeg4(2), known_feature_points(names), f);
  EXPECT_TRUE(mapping.ok()) << mapping.message();
  return *mapping;
}

TEST(FapMappingJson, RoundTrip) {
  const FapMapping mapping = sample_mapping();
  EXPECT_EQ(mapping.fapu.mns0_source, FapuSource::kMeasured);
  EXPECT_DOUBLE_EQ(mapping.fapu.mns0, 21);
  const nlohmann::json json = fap_mapping_to_json(mapping);
  Result<FapMapping> back = fap_mapping_from_json(nlohmann::json::parse(json.dump()), "fap_mapping");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->mark_names, mapping.mark_names);
  EXPECT_EQ(back->faps, mapping.faps);
  EXPECT_EQ(back->points.size(), mapping.points.size());
  ASSERT_EQ(back->neutral.rows(), mapping.neutral.rows());
  for (Eigen::Index i = 0; i < mapping.neutral.size(); ++i) {
    const double a = mapping.neutral(i), b = back->neutral(i);
    EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << i;
  }
  EXPECT_DOUBLE_EQ(back->fapu.mw0, mapping.fapu.mw0);
  EXPECT_EQ(back->fapu.mns0_source, mapping.fapu.mns0_source);
  EXPECT_EQ(fap_mapping_to_json(*back).dump(), json.dump());
}

TEST(FapMappingJson, BadFieldsAreNamed) {
  const nlohmann::json good = fap_mapping_to_json(sample_mapping());
  auto error = [&](const char* pointer, nlohmann::json value) {
    nlohmann::json bad = good;
    if (value.is_discarded()) {
      bad.erase(std::string(pointer).substr(1));
    } else {
      bad[nlohmann::json::json_pointer(pointer)] = value;
    }
    Result<FapMapping> r = fap_mapping_from_json(bad, "fap_mapping");
    EXPECT_FALSE(r.ok()) << pointer;
    return r.message();
  };
  EXPECT_NE(error("/dim", 4).find("fap_mapping.dim"), std::string::npos);
  EXPECT_NE(error("/feature_points/0/mark", "nobody").find("nobody"), std::string::npos);
  EXPECT_NE(error("/fapu/mw0", -3).find("fap_mapping.fapu.mw0"), std::string::npos);
  EXPECT_NE(error("/neutral", nlohmann::json::array()).find("fap_mapping.neutral"), std::string::npos);
  EXPECT_NE(error("/axes/source/0", 7).find("axes.source[0]"), std::string::npos);
  EXPECT_NE(error("/fapu", nlohmann::json(nlohmann::json::value_t::discarded)).find("fap_mapping.fapu is missing"), std::string::npos);
  EXPECT_FALSE(fap_mapping_from_json(nlohmann::json::array(), "fap_mapping").ok());
}

}  // namespace
}  // namespace avhmm
