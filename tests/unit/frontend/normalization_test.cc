// Feature normalisation against closed forms: pooled mean/stddev, z-scores, the running mean.
#include <gtest/gtest.h>

#include <cmath>

#include "avhmm/frontend/normalization.h"

namespace avhmm {
namespace {

TEST(Normalization, PooledStatisticsOverSequences) {
  // Dimension 0: 1,2,3 | 4,5 → mean 3, ML variance (4+1+0+1+4)/5 = 2. Dimension 1 constant.
  Eigen::MatrixXd a(3, 2), b(2, 2);
  a << 1, 7, 2, 7, 3, 7;
  b << 4, 7, 5, 7;
  Result<FeatureNormalization> n = estimate_normalization({a, Eigen::MatrixXd(0, 2), b}, 1e-3);
  ASSERT_TRUE(n.ok()) << n.message();
  EXPECT_NEAR(n->mean[0], 3.0, 1e-14);
  EXPECT_NEAR(n->stddev[0], std::sqrt(2.0), 1e-14);
  EXPECT_EQ(n->mean[1], 7.0);
  EXPECT_EQ(n->stddev[1], 1e-3);  // floored
  Eigen::MatrixXd z = a;
  ASSERT_TRUE(apply_normalization(*n, z).ok());
  EXPECT_NEAR(z(0, 0), -2.0 / std::sqrt(2.0), 1e-14);
  EXPECT_EQ(z(2, 1), 0.0);
  Eigen::VectorXd f = b.row(1).transpose();
  ASSERT_TRUE(normalize_frame(*n, f).ok());
  EXPECT_NEAR(f[0], 2.0 / std::sqrt(2.0), 1e-14);
}

TEST(Normalization, LargeOffsetDoesNotCancel) {
  Eigen::MatrixXd a(4, 1);
  a << 1e9 + 1, 1e9 - 1, 1e9 + 1, 1e9 - 1;
  Result<FeatureNormalization> n = estimate_normalization({a});
  EXPECT_NEAR(n->stddev[0], 1.0, 1e-9);
}

TEST(Normalization, RunningMeanFollowsClosedForm) {
  FeatureNormalization model;
  model.mean = Eigen::VectorXd::Constant(1, 2.0);
  model.stddev = Eigen::VectorXd::Constant(1, 0.5);
  Result<RunningNormalizer> r = RunningNormalizer::Create(model, 10.0);
  ASSERT_TRUE(r.ok());
  // Constant input c: m_t = c + (1 − α)^t (m_0 − c), output (c − m_t) / σ.
  const double c = 5.0, alpha = 0.1;
  for (int t = 1; t <= 50; ++t) {
    Eigen::VectorXd x = Eigen::VectorXd::Constant(1, c);
    ASSERT_TRUE(r->apply(x).ok());
    const double m = c + std::pow(1 - alpha, t) * (2.0 - c);
    EXPECT_NEAR(r->current_mean()[0], m, 1e-12);
    EXPECT_NEAR(x[0], (c - m) / 0.5, 1e-11);
  }
  r->reset();
  EXPECT_EQ(r->current_mean()[0], 2.0);
}

TEST(Normalization, Errors) {
  EXPECT_NE(estimate_normalization({}).message().find("no frames"), std::string::npos);
  EXPECT_NE(estimate_normalization({Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 4)})
                .message()
                .find("sequence 1 has 4 columns"),
            std::string::npos);
  FeatureNormalization n;
  n.mean = Eigen::VectorXd::Zero(2);
  n.stddev = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_NE(apply_normalization(n, x).message().find("stddev[0]"), std::string::npos);
  n.stddev.setOnes();
  Eigen::MatrixXd wrong = Eigen::MatrixXd::Zero(3, 5);
  EXPECT_NE(apply_normalization(n, wrong).message().find("expected 2"), std::string::npos);
  EXPECT_FALSE(RunningNormalizer::Create(n, 0.5).ok());
}

}  // namespace
}  // namespace avhmm
