// Stage 2: the audio-only HMM, re-estimation of μ^a and Σ^a with π, A, c fixed, and the two
// feed-back rules — kConditional keeps p(o_v | o_a) exactly and stays positive definite,
// kPaper reports (and repairs) the joint covariances it breaks.
#include "avhmm/hmm/audio_adaptation.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "avhmm/common/random.h"
#include "avhmm/hmm/gaussian.h"
#include "avhmm/hmm/initialize.h"

namespace avhmm {
namespace {

constexpr int kAudio = 3, kVisual = 2;

// Audio-visual frames: visual = a linear function of audio + noise, so that Σ^av matters.
std::vector<Eigen::MatrixXd> av_sequences(int count, int length, double audio_shift, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Eigen::MatrixXd> out;
  for (int s = 0; s < count; ++s) {
    Eigen::MatrixXd X(length, kAudio + kVisual);
    int state = 0;
    for (int t = 0; t < length; ++t) {
      if (rng.uniform() < 0.15) state = (state + 1) % 3;
      for (int d = 0; d < kAudio; ++d) X(t, d) = 2.0 * ((state + d) % 3) + rng.normal() + audio_shift;
      X(t, 3) = 0.8 * X(t, 0) - 0.3 * X(t, 1) + 0.2 * rng.normal();
      X(t, 4) = 0.5 * X(t, 2) + state + 0.3 * rng.normal();
    }
    out.push_back(X);
  }
  return out;
}

AvHmm trained_av_model(CovarianceType type) {
  const auto data = av_sequences(4, 150, 0.0, 1);
  auto hmm = initialize_model(data, 3, 2, type, 5);
  EXPECT_TRUE(hmm.ok());
  BaumWelchOptions options;
  options.max_iterations = 5;
  EXPECT_TRUE(baum_welch(data, options, &*hmm).ok());
  return AvHmm{*hmm, kAudio};
}

std::vector<Eigen::MatrixXd> audio_only(const std::vector<Eigen::MatrixXd>& av) {
  std::vector<Eigen::MatrixXd> out;
  for (const auto& X : av) out.push_back(X.leftCols(kAudio));
  return out;
}

class Adaptation : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(Adaptation, AudioMarginalHmmKeepsTransitionsAndWeights) {
  const AvHmm av = trained_av_model(GetParam());
  auto audio = audio_marginal_hmm(av);
  ASSERT_TRUE(audio.ok()) << audio.message();
  EXPECT_EQ(audio->transition, av.hmm.transition);
  EXPECT_EQ(audio->initial, av.hmm.initial);
  EXPECT_EQ(audio->weights, av.hmm.weights);
  EXPECT_EQ(audio->dim(), kAudio);
  EXPECT_EQ(audio->covariances[3], av.hmm.covariances[3].topLeftCorner(kAudio, kAudio));
  EXPECT_FALSE(audio_marginal_hmm(AvHmm{av.hmm, 5}).ok());
}

TEST_P(Adaptation, ReestimatesOnlyAudioMeansAndCovariancesAndKeepsTheConditional) {
  const AvHmm av = trained_av_model(GetParam());
  // A "new speaker": audio shifted by +0.7 and with a different spread.
  auto shifted = audio_only(av_sequences(4, 150, 0.7, 2));
  for (auto& X : shifted) X *= 1.3;
  AdaptationOptions options;
  options.training.max_iterations = 4;
  options.feedback = FeedbackRule::kConditional;
  auto r = adapt_audio(av, shifted, options);
  ASSERT_TRUE(r.ok()) << r.message();
  // π, A and c fixed; the audio model learned the new data.
  EXPECT_EQ(r->model.hmm.transition, av.hmm.transition);
  EXPECT_EQ(r->model.hmm.initial, av.hmm.initial);
  EXPECT_EQ(r->model.hmm.weights, av.hmm.weights);
  EXPECT_GT(r->training.final_log_likelihood, r->training.iterations.front().log_likelihood);
  EXPECT_GT(r->model.hmm.means.leftCols(kAudio).mean(), av.hmm.means.leftCols(kAudio).mean() + 0.5);
  EXPECT_TRUE(validate(r->model.hmm).ok()) << validate(r->model.hmm).message();
  EXPECT_EQ(r->feedback.repaired_covariances, 0);
  for (int k = 0; k < av.hmm.num_components(); ++k) {
    const Eigen::MatrixXd& s0 = av.hmm.covariances[k];
    const Eigen::MatrixXd& s1 = r->model.hmm.covariances[k];
    EXPECT_LT((s1.topLeftCorner(kAudio, kAudio) - r->audio.covariances[k]).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(s1).info(), Eigen::Success);
    // p(o_v | o_a): regression, residual and intercept unchanged.
    auto conditional = [&](const Eigen::MatrixXd& s, const Eigen::RowVectorXd& mu, Eigen::MatrixXd* b,
                           Eigen::MatrixXd* res, Eigen::VectorXd* c) {
      const Eigen::MatrixXd sa = s.topLeftCorner(kAudio, kAudio);
      *b = s.bottomLeftCorner(kVisual, kAudio) * sa.inverse();  // explicit inverse: an independent route
      *res = s.bottomRightCorner(kVisual, kVisual) - *b * s.topRightCorner(kAudio, kVisual);
      *c = mu.tail(kVisual).transpose() - *b * mu.head(kAudio).transpose();
    };
    Eigen::MatrixXd b0, b1, r0, r1;
    Eigen::VectorXd c0, c1;
    conditional(s0, av.hmm.means.row(k), &b0, &r0, &c0);
    conditional(s1, r->model.hmm.means.row(k), &b1, &r1, &c1);
    EXPECT_LT((b1 - b0).cwiseAbs().maxCoeff(), 1e-9) << "component " << k;
    EXPECT_LT((r1 - r0).cwiseAbs().maxCoeff(), 1e-9) << "component " << k;
    EXPECT_LT((c1 - c0).cwiseAbs().maxCoeff(), 1e-9) << "component " << k;
  }
}

TEST_P(Adaptation, PaperRuleReplacesTheAudioBlocksOnly) {
  const AvHmm av = trained_av_model(GetParam());
  AdaptationOptions options;
  options.training.max_iterations = 3;
  options.feedback = FeedbackRule::kPaper;
  auto r = adapt_audio(av, audio_only(av_sequences(3, 150, 0.3, 3)), options);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(validate(r->model.hmm).ok());
  for (int k = 0; k < av.hmm.num_components(); ++k) {
    EXPECT_EQ(r->model.hmm.means.row(k).tail(kVisual), av.hmm.means.row(k).tail(kVisual));
    EXPECT_EQ(r->model.hmm.covariances[k].bottomRightCorner(kVisual, kVisual),
              av.hmm.covariances[k].bottomRightCorner(kVisual, kVisual));
    EXPECT_EQ(r->model.hmm.covariances[k].topLeftCorner(kAudio, kAudio), r->audio.covariances[k]);
  }
}

INSTANTIATE_TEST_SUITE_P(FullAndDiagonal, Adaptation,
                         ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) {
                           return info.param == CovarianceType::kFull ? "Full" : "Diagonal";
                         });

// One audio and one visual dimension with correlation 0.99: halving the audio variance
// while keeping Σ^av makes det Σ = 0.5 - 0.98 < 0.
TEST(Feedback, PaperRuleDetectsAndRepairsANonPositiveDefiniteJoint) {
  GmmHmm joint;
  joint.covariance_type = CovarianceType::kFull;
  joint.initial = Eigen::VectorXd::Ones(1);
  joint.transition = Eigen::MatrixXd::Ones(1, 1);
  joint.weights = Eigen::MatrixXd::Ones(1, 1);
  joint.means = Eigen::RowVector2d(0.0, 1.0);
  Eigen::Matrix2d s;
  s << 1.0, 0.99, 0.99, 1.0;
  joint.covariances = {s};
  const AvHmm av{joint, 1};
  auto audio = audio_marginal_hmm(av);
  ASSERT_TRUE(audio.ok());
  audio->covariances[0](0, 0) = 0.5;
  audio->means(0, 0) = 0.2;

  FeedbackReport paper;
  auto p = feed_back_audio(av, *audio, FeedbackRule::kPaper, &paper);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(paper.repaired_covariances, 1);
  const Eigen::MatrixXd& fixed = p->hmm.covariances[0];
  EXPECT_EQ(fixed(0, 0), 0.5);
  EXPECT_EQ(fixed(1, 1), 1.0);
  EXPECT_LT(std::abs(fixed(0, 1)), 0.99);
  // Schur complement left at the documented margin: 1 - s²·0.99²/0.5 = 1e-3.
  EXPECT_NEAR(fixed(1, 1) - fixed(0, 1) * fixed(0, 1) / fixed(0, 0), 1e-3, 1e-12);
  EXPECT_NEAR(paper.smallest_shrink, std::sqrt(0.999 * 0.5) / 0.99, 1e-12);

  FeedbackReport conditional;
  auto c = feed_back_audio(av, *audio, FeedbackRule::kConditional, &conditional);
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(conditional.repaired_covariances, 0);
  const Eigen::MatrixXd& rebuilt = c->hmm.covariances[0];
  EXPECT_NEAR(rebuilt(0, 1), 0.5 * 0.99, 1e-15);                       // B Σ^a' with B = 0.99
  EXPECT_NEAR(rebuilt(1, 1), (1 - 0.99 * 0.99) + 0.99 * 0.99 * 0.5, 1e-15);  // R + B Σ^a' Bᵀ
  EXPECT_NEAR(c->hmm.means(0, 1), 1.0 + 0.99 * 0.2, 1e-15);           // μ^v + B Δμ^a
}

}  // namespace
}  // namespace avhmm
