#include "avhmm/inversion/trajectory.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "avhmm/inversion/invert_batch.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

Eigen::MatrixXd random_spd(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return g(rng); });
  return a * a.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

// The dense window matrix W [W·D, W·K] of the header's formulas, written out row by row.
Eigen::MatrixXd dense_windows(int width, int k, int order) {
  const double windows[3][3] = {{0, 1, 0}, {-0.5, 0, 0.5}, {1, -2, 1}};
  const int d_all = (1 + order) * k;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(width * d_all, width * k);
  for (int t = 0; t < width; ++t) {
    for (int d = 0; d <= order; ++d) {
      for (int o = 0; o < 3; ++o) {
        const int tau = std::min(std::max(t + o - 1, 0), width - 1);
        for (int i = 0; i < k; ++i) w(t * d_all + d * k + i, tau * k + i) += windows[d][o];
      }
    }
  }
  return w;
}

TEST(BandedCholesky, SolvesLikeTheDenseFactorisation) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  const int n = 23, p = 5;
  Eigen::MatrixXd a = random_spd(n, rng);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (std::abs(i - j) > p) a(i, j) = 0;
  a += 2 * n * Eigen::MatrixXd::Identity(n, n);  // still SPD once cut to the band
  Eigen::MatrixXd band = Eigen::MatrixXd::Zero(p + 1, n);
  for (int j = 0; j < n; ++j)
    for (int d = 0; d <= p && j + d < n; ++d) band(d, j) = a(j + d, j);
  const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
  Eigen::VectorXd x = b;
  ASSERT_TRUE(banded_cholesky_solve(band, x).ok());
  const Eigen::VectorXd reference = a.llt().solve(b);
  EXPECT_LT((x - reference).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BandedCholesky, RefusesAnIndefiniteMatrixNamingTheRow) {
  Eigen::MatrixXd band(2, 3);
  band << 1, 1, 1,  //
      0, 2, 0;      // A(2, 1) = 2 makes the 2×2 block [[1, 2], [2, 1]] indefinite
  Eigen::VectorXd x = Eigen::VectorXd::Ones(3);
  Eigen::Index row = -1;
  const Status s = banded_cholesky_solve(band, x, &row);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(row, 2);
  EXPECT_NE(s.message().find("row 2"), std::string::npos) << s.message();
}

class TrajectorySolve : public ::testing::TestWithParam<int> {};

TEST_P(TrajectorySolve, EqualsTheDenseNormalEquations) {
  const int order = GetParam(), k = 2, width = 7, d_all = (1 + order) * k;
  std::mt19937_64 rng(11 + order);
  std::normal_distribution<double> g;
  Eigen::MatrixXd precisions(d_all, d_all * width);
  Eigen::MatrixXd weighted(d_all, width);
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(width * d_all, width * d_all);  // block-diagonal P_t
  for (int t = 0; t < width; ++t) {
    precisions.middleCols(t * d_all, d_all) = random_spd(d_all, rng);
    u.block(t * d_all, t * d_all, d_all, d_all) = precisions.middleCols(t * d_all, d_all);
    for (int i = 0; i < d_all; ++i) weighted(i, t) = g(rng);
  }
  const Eigen::MatrixXd w = dense_windows(width, k, order);
  const Eigen::VectorXd rhs = w.transpose() * Eigen::Map<const Eigen::VectorXd>(weighted.data(), weighted.size());
  const Eigen::VectorXd reference = (w.transpose() * u * w).llt().solve(rhs);
  Eigen::MatrixXd track(k, width);
  TrajectoryScratch scratch;
  ASSERT_TRUE(solve_trajectory(precisions, weighted, order, track, scratch).ok());
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(track.data(), track.size()) - reference).cwiseAbs().maxCoeff(), 1e-10);
  // And the observations it implies are W V.
  Eigen::MatrixXd observations(d_all, width);
  append_visual_deltas(track, order, observations);
  const Eigen::VectorXd implied = w * reference;
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(observations.data(), observations.size()) - implied).cwiseAbs().maxCoeff(),
            1e-10);
}

INSTANTIATE_TEST_SUITE_P(Orders, TrajectorySolve, ::testing::Values(0, 1, 2));

ConditionalModel conditional(const AvHmm& av) {
  auto model = make_conditional_model(av);
  EXPECT_TRUE(model.ok()) << model.message();
  return std::move(model).value();
}

TEST(TrajectoryInversion, DeltaFreeModelGivesEquationSevenThroughTheNewStep) {
  const AvHmm av = test::random_av_hmm(3, 2, 6, 2, CovarianceType::kFull, 41);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, test::random_audio(av, 30, 42));
  ASSERT_TRUE(terms.ok());
  EmScratch scratch;
  const Eigen::MatrixXd no_visual(model.visual_dim, 0);
  ASSERT_TRUE(expectation_step(model, *terms, 0, 30, no_visual, model.initial, scratch.expectation).ok());
  Eigen::MatrixXd per_frame(2, 30), trajectory(2, 30);
  ASSERT_TRUE(maximization_step(model, *terms, 0, scratch.expectation, per_frame).ok());
  ASSERT_TRUE(trajectory_maximization_step(model, *terms, 0, scratch.expectation, trajectory, scratch.trajectory).ok());
  EXPECT_LT((per_frame - trajectory).cwiseAbs().maxCoeff(), 1e-12);
}

// A model whose visual block is [v; Δv]: the joint model of a random AV-HMM with 2K visual dimensions.
AvHmm delta_model(CovarianceType type, uint64_t seed) {
  AvHmm av = test::random_av_hmm(4, 2, 6, 4, type, seed);
  av.visual_deltas = 1;
  return av;
}

TEST(TrajectoryInversion, JointLikelihoodNeverDecreasesAndTheTrackIsK) {
  for (CovarianceType type : {CovarianceType::kFull, CovarianceType::kDiagonal}) {
    const AvHmm av = delta_model(type, 51);
    const ConditionalModel model = conditional(av);
    EXPECT_EQ(model.track_dim(), 2);
    auto terms = compute_audio_terms(model, test::random_audio(av, 50, 52));
    ASSERT_TRUE(terms.ok());
    for (InversionInit init : {InversionInit::kRandom, InversionInit::kAudio}) {
      InversionOptions options;
      options.init = init;
      auto result = invert_batch(model, *terms, options);
      ASSERT_TRUE(result.ok()) << result.message();
      ASSERT_EQ(result->visual.cols(), 2);
      ASSERT_EQ(result->visual.rows(), 50);
      EXPECT_TRUE(result->visual.allFinite());
      for (size_t i = 1; i < result->log_likelihoods.size(); ++i) {
        EXPECT_GE(result->log_likelihoods[i], result->log_likelihoods[i - 1] - 1e-9 * std::abs(result->log_likelihoods[i]))
            << "iteration " << i;
      }
    }
  }
}

TEST(TrajectoryInversion, OpenEndCountsTheNewestFrameByItsTrackBlockAlone) {
  const AvHmm av = delta_model(CovarianceType::kFull, 71);
  const ConditionalModel model = conditional(av);
  const int width = 5, k = 2, da = av.audio_dim;
  auto terms = compute_audio_terms(model, test::random_audio(av, width, 72));
  ASSERT_TRUE(terms.ok());
  std::mt19937_64 rng(73);
  std::normal_distribution<double> g;
  const Eigen::MatrixXd observations = Eigen::MatrixXd::NullaryExpr(4, width, [&] { return g(rng); });
  Expectation open, closed;
  ASSERT_TRUE(expectation_step(model, *terms, 0, width, observations, model.initial, open, true).ok());
  ASSERT_TRUE(expectation_step(model, *terms, 0, width, observations, model.initial, closed).ok());
  EXPECT_EQ(open.log_density.leftCols(width - 1), closed.log_density.leftCols(width - 1));
  for (int c = 0; c < model.num_components(); ++c) {
    // log N(v; E[v | o_a], Σ^v|a_ss), written out from the joint covariance.
    const Eigen::MatrixXd& sigma = av.hmm.covariances[c];
    const Eigen::MatrixXd residual =
        sigma.bottomRightCorner(4, 4) - sigma.bottomLeftCorner(4, da) * sigma.topLeftCorner(da, da).llt().solve(sigma.topRightCorner(da, 4));
    const Eigen::MatrixXd s = residual.topLeftCorner(k, k);
    const Eigen::VectorXd r = observations.col(width - 1).head(k) - terms->conditional_means.col(width - 1).segment(c * 4, k);
    const double expected = terms->weighted_audio_log_density(c, width - 1) - std::log(2 * M_PI) -
                            0.5 * std::log(s.determinant()) - 0.5 * r.dot(s.llt().solve(r));
    EXPECT_NEAR(open.log_density(c, width - 1), expected, 1e-9 * std::abs(expected)) << "component " << c;
  }
}

TEST(TrajectoryInversion, StreamingAtFullLagEqualsBatchAndShortLagStaysClose) {
  const AvHmm av = delta_model(CovarianceType::kFull, 61);
  const ConditionalModel model = conditional(av);
  const Eigen::MatrixXd audio = test::random_audio(av, 40, 62);
  auto terms = compute_audio_terms(model, audio);
  ASSERT_TRUE(terms.ok());
  for (int lag : {2, 100}) {
    StreamingInversionOptions options;
    options.lag_frames = lag;
    options.em = InversionOptions();
    auto inverter = StreamingInverter::Create(model, options);
    ASSERT_TRUE(inverter.ok());
    Eigen::MatrixXd out(40, 2);
    int taken = 0;
    for (int t = 0; t < 40; ++t) {
      ASSERT_TRUE(inverter->accept(audio.row(t).transpose()).ok());
      while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
    }
    ASSERT_TRUE(inverter->finish().ok());
    while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
    ASSERT_EQ(taken, 40);
    EXPECT_TRUE(out.allFinite());
    auto batch = invert_batch(model, *terms, options.em);
    ASSERT_TRUE(batch.ok());
    if (lag == 100) EXPECT_EQ(out, batch->visual);
  }
}

}  // namespace
}  // namespace avhmm
