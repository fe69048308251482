#include "avhmm/inversion/invert_batch.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "inversion/literal_inversion_support.h"
#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

struct Case {
  CovarianceType type;
  int states, mixtures, audio_dim, visual_dim;
};

class InversionTest : public ::testing::TestWithParam<Case> {};

ConditionalModel conditional(const AvHmm& av) {
  auto model = make_conditional_model(av);
  EXPECT_TRUE(model.ok()) << model.message();
  return std::move(model).value();
}

TEST_P(InversionTest, FactorisedEqualsLiteralEquationSeven) {
  const Case p = GetParam();
  const AvHmm av = test::random_av_hmm(p.states, p.mixtures, p.audio_dim, p.visual_dim, p.type, 11);
  const Eigen::MatrixXd audio = test::random_audio(av, 40, 12);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, audio);
  ASSERT_TRUE(terms.ok()) << terms.message();
  InversionOptions options;
  options.init = InversionInit::kRandom;
  options.seed = 5;
  options.max_iterations = 6;
  options.tolerance = -1;  // run every iteration
  auto initial = initial_visual_estimate(model, *terms, options);
  ASSERT_TRUE(initial.ok());
  auto ours = invert_window(model, *terms, 0, terms->num_frames(), model.initial, *initial, options);
  ASSERT_TRUE(ours.ok()) << ours.message();
  const test::LiteralInversion oracle = test::invert_literally(av, audio, *initial, options.max_iterations);
  EXPECT_LT((ours->visual - oracle.visual).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(ours->log_likelihoods.size(), oracle.log_likelihoods.size());
  for (size_t i = 0; i < oracle.log_likelihoods.size(); ++i) {
    EXPECT_NEAR(ours->log_likelihoods[i], oracle.log_likelihoods[i], 1e-9 * std::abs(oracle.log_likelihoods[i]));
  }
}

TEST_P(InversionTest, JointLikelihoodNeverDecreases) {
  const Case p = GetParam();
  const AvHmm av = test::random_av_hmm(p.states, p.mixtures, p.audio_dim, p.visual_dim, p.type, 21);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, test::random_audio(av, 60, 22));
  ASSERT_TRUE(terms.ok());
  for (InversionInit init : {InversionInit::kRandom, InversionInit::kAudio}) {
    InversionOptions options;
    options.init = init;
    auto result = invert_batch(model, *terms, options);
    ASSERT_TRUE(result.ok()) << result.message();
    for (size_t i = 1; i < result->log_likelihoods.size(); ++i) {
      EXPECT_GE(result->log_likelihoods[i], result->log_likelihoods[i - 1] - 1e-9 * std::abs(result->log_likelihoods[i]))
          << "iteration " << i;
    }
    EXPECT_TRUE(result->visual.allFinite());
  }
}

TEST_P(InversionTest, RandomAndAudioStartsReachTheSameFixedPoint) {
  const Case p = GetParam();
  // The claim needs the audio to dominate the posteriors; with few audio dimensions EM can
  // have several fixed points (seen with 6 audio against 3 visual dimensions).
  if (p.audio_dim < 4 * p.visual_dim) GTEST_SKIP() << "audio does not dominate in this case";
  const AvHmm av = test::random_av_hmm(p.states, p.mixtures, p.audio_dim, p.visual_dim, p.type, 31);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, test::random_audio(av, 50, 32));
  InversionOptions options;
  options.max_iterations = 200;
  options.tolerance = 1e-10;
  options.init = InversionInit::kAudio;
  auto from_audio = invert_batch(model, *terms, options);
  options.init = InversionInit::kRandom;
  auto from_random = invert_batch(model, *terms, options);
  ASSERT_TRUE(from_audio.ok() && from_random.ok());
  EXPECT_TRUE(from_audio->converged && from_random->converged);
  // With many audio dimensions against few visual ones the posterior is dominated by the
  // audio, so EM has one attracting fixed point here.
  EXPECT_LT((from_audio->visual - from_random->visual).cwiseAbs().maxCoeff(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Covariances, InversionTest,
                         ::testing::Values(Case{CovarianceType::kFull, 4, 2, 12, 2},
                                           Case{CovarianceType::kDiagonal, 5, 3, 12, 2},
                                           Case{CovarianceType::kFull, 3, 2, 6, 3}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.type == CovarianceType::kFull ? "Full" : "Diagonal") +
                                  std::to_string(info.index);
                         });

TEST(Inversion, SingleGaussianGivesTheConditionalMeanInClosedForm) {
  // N = M = 1: γ = 1, so eq. (7) is o_v = μ^v − (Φ^v)^-1 Φ^va (o_a − μ^a), computed here from
  // the inverse of the joint covariance, independent of the factorisation.
  const AvHmm av = test::random_av_hmm(1, 1, 5, 2, CovarianceType::kFull, 41);
  const Eigen::MatrixXd audio = test::random_audio(av, 10, 42);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, audio);
  InversionOptions options;
  options.init = InversionInit::kRandom;
  auto result = invert_batch(model, *terms, options);
  ASSERT_TRUE(result.ok());
  const Eigen::MatrixXd phi = av.hmm.covariances[0].inverse();
  const Eigen::MatrixXd phi_v = phi.bottomRightCorner(2, 2), phi_va = phi.bottomLeftCorner(2, 5);
  for (int t = 0; t < 10; ++t) {
    const Eigen::VectorXd oa = audio.row(t).transpose() - av.hmm.means.row(0).head(5).transpose();
    const Eigen::VectorXd expected = av.hmm.means.row(0).tail(2).transpose() - phi_v.inverse() * phi_va * oa;
    EXPECT_LT((result->visual.row(t).transpose() - expected).cwiseAbs().maxCoeff(), 1e-9) << "frame " << t;
  }
  EXPECT_LE(result->iterations, 2);  // exact after the first update
}

TEST(Inversion, HandBuiltTwoStateModelFollowsTheStates) {
  // Two states far apart in a 1-D audio space, each with visual mean ±1 and no audio-visual
  // correlation: the estimate is the active state's visual mean, frame by frame.
  AvHmm av;
  av.audio_dim = 1;
  av.hmm.covariance_type = CovarianceType::kDiagonal;
  av.hmm.initial = Eigen::Vector2d(0.5, 0.5);
  av.hmm.transition.resize(2, 2);
  av.hmm.transition << 0.9, 0.1, 0.1, 0.9;
  av.hmm.weights = Eigen::MatrixXd::Ones(2, 1);
  av.hmm.means.resize(2, 2);
  av.hmm.means << -100.0, -1.0, 100.0, 1.0;
  av.hmm.covariances = {Eigen::Vector2d(1.0, 0.25).asDiagonal(), Eigen::Vector2d(1.0, 0.25).asDiagonal()};
  Eigen::MatrixXd audio(6, 1);
  audio << -100, -99, 101, 100, -101, 100;
  const ConditionalModel model = conditional(av);
  auto result = invert_batch(model, *compute_audio_terms(model, audio), InversionOptions{});
  ASSERT_TRUE(result.ok());
  Eigen::VectorXd expected(6);
  expected << -1, -1, 1, 1, -1, 1;
  EXPECT_LT((result->visual.col(0) - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Inversion, MmseEqualsPosteriorWeightedConditionalMeans) {
  // For a diagonal model E[o_v | o_a, j, m] = μ^v_jm; with one state, MMSE is then the
  // mixture-posterior average of the μ^v computed directly here.
  const AvHmm av = test::random_av_hmm(1, 3, 4, 2, CovarianceType::kDiagonal, 51);
  const Eigen::MatrixXd audio = test::random_audio(av, 8, 52);
  const ConditionalModel model = conditional(av);
  auto mmse = mmse_from_audio(model, *compute_audio_terms(model, audio));
  ASSERT_TRUE(mmse.ok());
  for (int t = 0; t < 8; ++t) {
    Eigen::Vector3d w;
    for (int m = 0; m < 3; ++m) {
      const Eigen::VectorXd var = av.hmm.covariances[m].diagonal().head(4);
      const Eigen::VectorXd d = audio.row(t).transpose() - av.hmm.means.row(m).head(4).transpose();
      w[m] = av.hmm.weights(0, m) * std::exp(-0.5 * (d.array().square() / var.array()).sum()) /
             std::sqrt(var.prod());
    }
    w /= w.sum();
    const Eigen::Vector2d expected = (av.hmm.means.leftCols(6).rightCols(2).transpose() * w);
    EXPECT_LT((mmse->row(t).transpose() - expected).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Inversion, RejectsMismatchedAndNonFiniteAudio) {
  const AvHmm av = test::random_av_hmm(2, 1, 4, 2, CovarianceType::kFull, 61);
  const ConditionalModel model = conditional(av);
  auto wrong = compute_audio_terms(model, Eigen::MatrixXd::Zero(5, 3));
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.message(), "inversion: audio features have 3 dimensions, the model expects 4");
  Eigen::MatrixXd audio = Eigen::MatrixXd::Zero(5, 4);
  audio(3, 1) = std::nan("");
  auto nan = compute_audio_terms(model, audio);
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.message(), "inversion: audio frame 3 has a non-finite feature");
}

TEST(Inversion, NonPositiveDefiniteJointCovarianceIsNamed) {
  AvHmm av = test::random_av_hmm(2, 2, 3, 2, CovarianceType::kFull, 71);
  // Make component (1, 0)'s visual block too small for its cross-covariance.
  Eigen::MatrixXd& sigma = av.hmm.covariances[2];
  sigma.bottomRightCorner(2, 2) = 1e-6 * Eigen::MatrixXd::Identity(2, 2);
  sigma.topRightCorner(3, 2).setConstant(0.5);
  sigma.bottomLeftCorner(2, 3).setConstant(0.5);
  auto model = make_conditional_model(av);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.message().find("component (state 1, mixture 0)"), std::string::npos) << model.message();
}

TEST(Inversion, AudioThatTheTransitionsRuleOutStillMatchesTheOracle) {
  // Trained models have exact zeros in A. Here the audio walks 0 → 2 → 1 → 0, each step
  // ruled out by a cyclic A (0 → 1 → 2 → 0 only), with covariances shrunk so that the
  // densities of the states differ by e^1000 and more: the scaled recursions must re-shift
  // those frames (or fall back to the log domain) and still give the literal eq. (7).
  AvHmm av = test::random_av_hmm(3, 2, 6, 2, CovarianceType::kFull, 131);
  for (Eigen::MatrixXd& sigma : av.hmm.covariances) sigma *= 1e-3;
  av.hmm.transition << 0.8, 0.2, 0.0,  //
      0.0, 0.8, 0.2,                   //
      0.2, 0.0, 0.8;
  av.hmm.initial = Eigen::Vector3d(1.0, 0.0, 0.0);
  const int walk[] = {0, 0, 2, 2, 1, 1, 0, 0, 2, 1};
  Eigen::MatrixXd audio(10, 6);
  for (int t = 0; t < 10; ++t) audio.row(t) = av.hmm.means.row(walk[t] * 2).head(6);
  const ConditionalModel model = conditional(av);
  auto terms = compute_audio_terms(model, audio);
  ASSERT_TRUE(terms.ok()) << terms.message();
  InversionOptions options;
  options.init = InversionInit::kRandom;
  options.seed = 3;
  options.max_iterations = 4;
  options.tolerance = -1;
  auto initial = initial_visual_estimate(model, *terms, options);
  ASSERT_TRUE(initial.ok());
  auto ours = invert_window(model, *terms, 0, 10, model.initial, *initial, options);
  ASSERT_TRUE(ours.ok()) << ours.message();
  const test::LiteralInversion oracle = test::invert_literally(av, audio, *initial, options.max_iterations);
  EXPECT_LT((ours->visual - oracle.visual).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(ours->log_likelihoods.size(), oracle.log_likelihoods.size());
  for (size_t i = 0; i < oracle.log_likelihoods.size(); ++i) {
    EXPECT_NEAR(ours->log_likelihoods[i], oracle.log_likelihoods[i], 1e-9 * std::abs(oracle.log_likelihoods[i]));
  }
  EXPECT_TRUE(ours->visual.allFinite());
}

}  // namespace
}  // namespace avhmm
