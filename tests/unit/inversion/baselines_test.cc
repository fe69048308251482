#include "avhmm/inversion/baselines.h"

#include <gtest/gtest.h>

#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

TEST(Baselines, ViterbiGivesTheDecodedStatesVisualMeans) {
  // Two states far apart in audio: the Viterbi path is the obvious one, and each frame gets
  // its state's weighted visual mean Σ_m c_jm μ^v_jm.
  AvHmm av;
  av.audio_dim = 1;
  av.hmm.covariance_type = CovarianceType::kDiagonal;
  av.hmm.initial = Eigen::Vector2d(0.5, 0.5);
  av.hmm.transition.resize(2, 2);
  av.hmm.transition << 0.8, 0.2, 0.2, 0.8;
  av.hmm.weights.resize(2, 2);
  av.hmm.weights << 0.25, 0.75, 0.5, 0.5;
  av.hmm.means.resize(4, 2);
  av.hmm.means << -50, 1.0, -50, 3.0, 50, -2.0, 50, 0.0;
  for (int c = 0; c < 4; ++c) av.hmm.covariances.push_back(Eigen::Vector2d(1.0, 1.0).asDiagonal());
  Eigen::MatrixXd audio(5, 1);
  audio << -50, -49, 51, 50, -50;
  const ConditionalModel model = *make_conditional_model(av);
  auto estimate = estimate_visual(InversionMethod::kViterbi, model, *compute_audio_terms(model, audio), {});
  ASSERT_TRUE(estimate.ok()) << estimate.message();
  Eigen::VectorXd expected(5);
  expected << 2.5, 2.5, -1.0, -1.0, 2.5;  // 0.25·1 + 0.75·3 and 0.5·(−2) + 0.5·0
  EXPECT_LT((estimate->col(0) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Baselines, EveryMethodRunsBehindTheSameInterface) {
  const AvHmm av = test::random_av_hmm(3, 2, 8, 2, CovarianceType::kFull, 7);
  const ConditionalModel model = *make_conditional_model(av);
  auto terms = compute_audio_terms(model, test::random_audio(av, 30, 8));
  for (auto method : {InversionMethod::kHmmi, InversionMethod::kViterbi, InversionMethod::kMmse}) {
    auto estimate = estimate_visual(method, model, *terms, {});
    ASSERT_TRUE(estimate.ok()) << inversion_method_name(method);
    EXPECT_EQ(estimate->rows(), 30);
    EXPECT_TRUE(estimate->allFinite());
    EXPECT_EQ(*parse_inversion_method(inversion_method_name(method)), method);
  }
  EXPECT_EQ(parse_inversion_method("lstm").message(), "unknown inversion method 'lstm', expected hmmi, viterbi or mmse");
}

}  // namespace
}  // namespace avhmm
