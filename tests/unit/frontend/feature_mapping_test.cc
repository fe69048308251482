// The noisy → clean feature mapping (SPLICE) against what it must do by construction:
// recover known per-cluster offsets, leave identity pairs alone, one frame = one row, refuse
// bad input naming it.
#include "avhmm/frontend/feature_mapping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

// Two clusters far apart in y (around ±5 in every dimension); the clean twin of a frame is
// the frame moved by +1 (cluster A) or −2 (cluster B) in dimension 0, +0.5 / 0 in dimension 1.
void two_clusters(std::vector<Eigen::MatrixXd>& noisy, std::vector<Eigen::MatrixXd>& clean) {
  Random random(7);
  for (int s = 0; s < 4; ++s) {
    Eigen::MatrixXd y(300, 3), x(300, 3);
    for (int t = 0; t < 300; ++t) {
      const bool a = (t + s) % 3 != 0;
      for (int d = 0; d < 3; ++d) y(t, d) = (a ? 5 : -5) + 0.3 * random.normal();
      x.row(t) = y.row(t);
      x(t, 0) += a ? 1.0 : -2.0;
      x(t, 1) += a ? 0.5 : 0.0;
    }
    noisy.push_back(y);
    clean.push_back(x);
  }
}

TEST(FeatureMapping, RecoversEachClustersOffset) {
  std::vector<Eigen::MatrixXd> noisy, clean;
  two_clusters(noisy, clean);
  FeatureMappingOptions options;
  options.components = 2;
  options.offset_prior_frames = 0;
  auto mapping = fit_feature_mapping(noisy, clean, options);
  ASSERT_TRUE(mapping.ok()) << mapping.message();
  ASSERT_TRUE(validate(*mapping).ok());
  // Cluster A holds 2/3 of the frames.
  const int a = mapping->means(0, 0) > 0 ? 0 : 1, b = 1 - a;
  EXPECT_NEAR(mapping->weights[a], 2.0 / 3, 0.01);
  EXPECT_NEAR(mapping->offsets(a, 0), 1.0, 1e-9);
  EXPECT_NEAR(mapping->offsets(a, 1), 0.5, 1e-9);
  EXPECT_NEAR(mapping->offsets(b, 0), -2.0, 1e-9);
  EXPECT_NEAR(mapping->offsets(b, 2), 0.0, 1e-9);
  for (size_t s = 0; s < noisy.size(); ++s) {
    Eigen::MatrixXd mapped = noisy[s];
    ASSERT_TRUE(apply_feature_mapping(*mapping, mapped).ok());
    EXPECT_LT((mapped - clean[s]).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(FeatureMapping, PriorShrinksOffsetsByTheFrameCount) {
  std::vector<Eigen::MatrixXd> noisy, clean;
  two_clusters(noisy, clean);
  FeatureMappingOptions options;
  options.components = 2;
  options.offset_prior_frames = 400;  // cluster B has 400 frames: its offset halves
  auto mapping = fit_feature_mapping(noisy, clean, options);
  ASSERT_TRUE(mapping.ok()) << mapping.message();
  const int b = mapping->means(0, 0) > 0 ? 1 : 0;
  EXPECT_NEAR(mapping->offsets(b, 0), -1.0, 1e-6);
}

TEST(FeatureMapping, IdentityPairsLeaveFramesAsTheyAre) {
  std::vector<Eigen::MatrixXd> noisy, clean;
  two_clusters(noisy, clean);
  auto mapping = fit_feature_mapping(noisy, noisy, FeatureMappingOptions{});
  ASSERT_TRUE(mapping.ok()) << mapping.message();
  EXPECT_EQ(mapping->offsets.cwiseAbs().maxCoeff(), 0.0);
  Eigen::MatrixXd mapped = noisy[1];
  ASSERT_TRUE(apply_feature_mapping(*mapping, mapped).ok());
  EXPECT_EQ(mapped, noisy[1]);
}

TEST(FeatureMapping, OneFrameIsOneRowAndTheSeedFixesTheFit) {
  std::vector<Eigen::MatrixXd> noisy, clean;
  two_clusters(noisy, clean);
  FeatureMappingOptions options;
  options.components = 8;
  auto m1 = fit_feature_mapping(noisy, clean, options), m2 = fit_feature_mapping(noisy, clean, options);
  ASSERT_TRUE(m1.ok() && m2.ok());
  EXPECT_EQ(m1->means, m2->means);
  EXPECT_EQ(m1->offsets, m2->offsets);
  Eigen::MatrixXd rows = noisy[2];
  ASSERT_TRUE(apply_feature_mapping(*m1, rows).ok());
  Eigen::VectorXd scratch;
  const Eigen::VectorXd norms = mapping_log_norms(*m1);
  for (int t = 0; t < 300; t += 37) {
    Eigen::VectorXd frame = noisy[2].row(t).transpose();
    map_frame(*m1, norms, frame, scratch);
    EXPECT_LT((frame.transpose() - rows.row(t)).cwiseAbs().maxCoeff(), 1e-12) << "frame " << t;
  }
}

TEST(FeatureMapping, RefusesBadInputNamingIt) {
  std::vector<Eigen::MatrixXd> noisy, clean;
  two_clusters(noisy, clean);
  auto message = [](const Result<FeatureMapping>& r) { return r.ok() ? std::string("ok") : r.message(); };
  EXPECT_EQ(message(fit_feature_mapping({}, {}, {})), "feature mapping: no frames to fit on");
  EXPECT_NE(message(fit_feature_mapping(noisy, {clean[0]}, {})).find("one clean twin each"), std::string::npos);
  std::vector<Eigen::MatrixXd> short_clean = clean;
  short_clean[1] = clean[1].topRows(10);
  EXPECT_NE(message(fit_feature_mapping(noisy, short_clean, {})).find("pair 1 is 300×3 noisy, 10×3 clean"),
            std::string::npos);
  std::vector<Eigen::MatrixXd> bad = noisy;
  bad[3](5, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(fit_feature_mapping(bad, clean, {})), "feature mapping: pair 3 has non-finite entries");
  FeatureMappingOptions many;
  many.components = 2000;
  EXPECT_EQ(message(fit_feature_mapping(noisy, clean, many)),
            "feature mapping: 1200 frames for 2000 components, expected at least one frame each");

  auto mapping = fit_feature_mapping(noisy, clean, FeatureMappingOptions{});
  ASSERT_TRUE(mapping.ok());
  Eigen::MatrixXd wide(4, 5);
  wide.setZero();
  EXPECT_EQ(apply_feature_mapping(*mapping, wide).message(),
            "feature mapping: frames have 5 dimensions, the mapping 3");
  FeatureMapping broken = *mapping;
  broken.weights[0] += 0.5;
  EXPECT_NE(validate(broken).message().find("weights sum to"), std::string::npos);
  broken = *mapping;
  broken.variances(1, 1) = 0;
  EXPECT_EQ(validate(broken).message(), "feature mapping: a variance <= 0, expected > 0");
}

}  // namespace
}  // namespace avhmm
