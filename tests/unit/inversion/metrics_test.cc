#include "avhmm/inversion/metrics.h"

#include <gtest/gtest.h>

namespace avhmm {
namespace {

TEST(Metrics, HandComputedAmseAndAcc) {
  // One dimension, truth 0,1,2,3 (μ = 1.5, σ² = 1.25), estimate 0,2,2,4 (μ' = 2, σ'² = 2).
  // ε = ((0)² + (1)² + 0 + (1)²) / (4 · 1.25) = 0.4.
  // ρ = Σ (o−μ)(o'−μ') / (T σ σ') = ((−1.5)(−2) + (−.5)(0) + (.5)(0) + (1.5)(2)) / (4 √1.25 √2) = 6 / (4 √2.5).
  Eigen::MatrixXd truth(4, 1), estimate(4, 1);
  truth << 0, 1, 2, 3;
  estimate << 0, 2, 2, 4;
  auto s = score_inversion(truth, estimate);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_NEAR(s->amse, 0.4, 1e-15);
  EXPECT_NEAR(s->acc, 6.0 / (4.0 * std::sqrt(2.5)), 1e-15);
}

TEST(Metrics, AveragesOverDimensionsAndIsScaleInvariantPerDimension) {
  Eigen::MatrixXd truth(4, 2), estimate(4, 2);
  truth << 0, 0, 1, 10, 2, 20, 3, 30;       // column 2 = 10 × column 1
  estimate << 0, 0, 2, 20, 2, 20, 4, 40;
  auto s = score_inversion(truth, estimate);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->amse, 0.4, 1e-12);
  EXPECT_NEAR(s->acc, 6.0 / (4.0 * std::sqrt(2.5)), 1e-12);
  auto perfect = score_inversion(truth, truth);
  EXPECT_NEAR(perfect->amse, 0.0, 1e-15);
  EXPECT_NEAR(perfect->acc, 1.0, 1e-15);
}

TEST(Metrics, ConstantTrackIsAnError) {
  Eigen::MatrixXd truth(3, 1), estimate(3, 1);
  truth << 1, 2, 3;
  estimate << 5, 5, 5;
  auto s = score_inversion(truth, estimate);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "scores: visual dimension 1 is constant in the estimate, so ε and ρ are undefined");
}

}  // namespace
}  // namespace avhmm
