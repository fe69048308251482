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
  auto running = RunningNormalizer::Create(*n);
  ASSERT_TRUE(running.ok());
  ASSERT_TRUE(running->apply(f).ok());
  EXPECT_NEAR(f[0], 2.0 / std::sqrt(2.0), 1e-14);
}

TEST(Normalization, LargeOffsetDoesNotCancel) {
  Eigen::MatrixXd a(4, 1);
  a << 1e9 + 1, 1e9 - 1, 1e9 + 1, 1e9 - 1;
  Result<FeatureNormalization> n = estimate_normalization({a});
  EXPECT_NEAR(n->stddev[0], 1.0, 1e-9);
}

TEST(Normalization, AdaptiveMeanIsTheMapEstimateThenForgets) {
  FeatureNormalization model;
  model.mean = Eigen::VectorXd::Constant(1, 2.0);
  model.stddev = Eigen::VectorXd::Constant(1, 0.5);
  model.adapt_prior_frames = 4;
  model.adapt_time_constant_frames = 10;
  Result<RunningNormalizer> r = RunningNormalizer::Create(model);
  ASSERT_TRUE(r.ok());
  // Constant input c. While n0 + t + 1 <= τ the mean is the MAP estimate
  //   m_t = (n0 m_0 + (t + 1) c) / (n0 + t + 1);
  // after that an exponential average with α = 1/τ from the last MAP value.
  const double c = 5.0, n0 = 4, tau = 10;
  double expected = 0;
  for (int t = 0; t < 40; ++t) {
    Eigen::VectorXd x = Eigen::VectorXd::Constant(1, c);
    ASSERT_TRUE(r->apply(x).ok());
    if (n0 + t + 1 <= tau) {
      expected = (n0 * 2.0 + (t + 1) * c) / (n0 + t + 1);
    } else {
      expected += (c - expected) / tau;
    }
    EXPECT_NEAR(r->current_mean()[0], expected, 1e-12) << "frame " << t;
    EXPECT_NEAR(x[0], (c - expected) / 0.5, 1e-11);
  }
  r->reset();
  EXPECT_EQ(r->current_mean()[0], 2.0);
}

TEST(Normalization, AdaptiveVarianceTracksTheInputsSpread) {
  FeatureNormalization model;
  model.mean = Eigen::VectorXd::Zero(1);
  model.stddev = Eigen::VectorXd::Constant(1, 1.0);
  model.adapt_prior_frames = 0;
  model.adapt_time_constant_frames = 1e9;  // never forgets: the running sample statistics
  model.adapt_variance = true;
  // ±3 alternating: after many frames mean → 0, variance → 9, so the output → ±1.
  Eigen::MatrixXd x(2000, 1);
  for (int t = 0; t < x.rows(); ++t) x(t, 0) = t % 2 ? 3.0 : -3.0;
  ASSERT_TRUE(apply_normalization(model, x).ok());
  EXPECT_NEAR(std::abs(x(1999, 0)), 1.0, 0.01);
  // The floor: a constant input cannot divide by a vanishing variance.
  Eigen::MatrixXd flat = Eigen::MatrixXd::Constant(500, 1, 7.0);
  ASSERT_TRUE(apply_normalization(model, flat).ok());
  EXPECT_TRUE(flat.allFinite());
  EXPECT_LE(std::abs(flat(499, 0)), 1e-9);
}

TEST(Normalization, BatchEqualsFrameByFrameAndOffIsTheGlobalNormalisation) {
  FeatureNormalization model;
  model.mean = Eigen::Vector2d(1.0, -2.0);
  model.stddev = Eigen::Vector2d(2.0, 0.25);
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(300, 2) * 3;
  for (bool adaptive : {false, true}) {
    model.adapt_prior_frames = adaptive ? 25 : 0;
    model.adapt_time_constant_frames = adaptive ? 60 : 0;
    model.adapt_variance = adaptive;
    Eigen::MatrixXd batch = x;
    ASSERT_TRUE(apply_normalization(model, batch).ok());
    auto r = RunningNormalizer::Create(model);
    ASSERT_TRUE(r.ok());
    for (int t = 0; t < x.rows(); ++t) {
      Eigen::VectorXd frame = x.row(t).transpose();
      ASSERT_TRUE(r->apply(frame).ok());
      EXPECT_EQ((frame.transpose() - batch.row(t)).cwiseAbs().maxCoeff(), 0.0) << "frame " << t;
    }
    if (!adaptive) {
      const Eigen::MatrixXd global = (x.rowwise() - model.mean.transpose()).array().rowwise() / model.stddev.transpose().array();
      EXPECT_LE((batch - global).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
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
  n.adapt_time_constant_frames = 0.5;
  EXPECT_NE(RunningNormalizer::Create(n).message().find("adapt_time_constant_frames"), std::string::npos);
  n.adapt_time_constant_frames = 10;
  n.adapt_prior_frames = -1;
  EXPECT_NE(apply_normalization(n, x).message().find("adapt_prior_frames"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
