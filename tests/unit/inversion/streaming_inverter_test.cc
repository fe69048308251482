#include "avhmm/inversion/streaming_inverter.h"

#include <gtest/gtest.h>

#include "avhmm/inversion/metrics.h"
#include "avhmm/inversion/visual_smoothing.h"
#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

Eigen::MatrixXd run_streaming(const ConditionalModel& model, const Eigen::MatrixXd& audio,
                              const StreamingInversionOptions& options, std::vector<int>* ready_after = nullptr) {
  auto inverter = StreamingInverter::Create(model, options);
  EXPECT_TRUE(inverter.ok());
  Eigen::MatrixXd out(audio.rows(), model.visual_dim);
  int taken = 0;
  for (Eigen::Index t = 0; t < audio.rows(); ++t) {
    EXPECT_TRUE(inverter->accept(audio.row(t).transpose()).ok());
    if (ready_after) ready_after->push_back(inverter->frames_ready() + taken);
    while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
  }
  EXPECT_TRUE(inverter->finish().ok());
  while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
  EXPECT_EQ(taken, audio.rows());
  return out;
}

class StreamingTest : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(StreamingTest, LagBeyondTheUtteranceEqualsBatchExactly) {
  const AvHmm av = test::random_av_hmm(4, 2, 10, 2, GetParam(), 81);
  const Eigen::MatrixXd audio = test::random_audio(av, 45, 82);
  const ConditionalModel model = *make_conditional_model(av);
  for (const auto& [init, sigma] : {std::pair{InversionInit::kAudio, 0.0}, std::pair{InversionInit::kRandom, 0.0},
                                    std::pair{InversionInit::kAudio, 1.0}}) {
    StreamingInversionOptions options;
    options.lag_frames = 45;
    options.em.init = init;
    options.em.smoothing_sigma_frames = sigma;  // batch smooths its result the same way
    const Eigen::MatrixXd streamed = run_streaming(model, audio, options);
    auto batch = invert_batch(model, *compute_audio_terms(model, audio), options.em);
    ASSERT_TRUE(batch.ok());
    EXPECT_EQ(streamed, batch->visual);  // bit for bit
  }
}

TEST_P(StreamingTest, EmitsEachFrameExactlyLagFramesLate) {
  const AvHmm av = test::random_av_hmm(3, 2, 8, 2, GetParam(), 91);
  const Eigen::MatrixXd audio = test::random_audio(av, 30, 92);
  StreamingInversionOptions options;
  options.lag_frames = 4;
  std::vector<int> ready_after;
  run_streaming(*make_conditional_model(av), audio, options, &ready_after);
  for (int t = 0; t < 30; ++t) EXPECT_EQ(ready_after[t], std::max(0, t + 1 - 4)) << "after frame " << t;
}

TEST_P(StreamingTest, ModerateLagTracksBatchClosely) {
  const AvHmm av = test::random_av_hmm(4, 2, 12, 2, GetParam(), 101);
  const Eigen::MatrixXd audio = test::random_audio(av, 200, 102);
  const ConditionalModel model = *make_conditional_model(av);
  auto batch = invert_batch(model, *compute_audio_terms(model, audio), InversionOptions{});
  StreamingInversionOptions options;
  options.lag_frames = 8;
  options.history_frames = 20;
  const Eigen::MatrixXd streamed = run_streaming(model, audio, options);
  auto agreement = score_inversion(batch->visual, streamed);
  ASSERT_TRUE(agreement.ok());
  EXPECT_GT(agreement->acc, 0.98);
}

INSTANTIATE_TEST_SUITE_P(Covariances, StreamingTest,
                         ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal));

// With smoothing, a frame streamed at lag L ≥ R (the kernel's radius) and a long history
// is the smoothed window estimate: the same frames smoothed offline from the unsmoothed
// stream of the same inverter agree closely (the window's estimates move a little between
// the frame's emission and its neighbours'); and at lag 0 only the past enters.
TEST_P(StreamingTest, SmoothingFollowsTheKernelAtTheLag) {
  const AvHmm av = test::random_av_hmm(4, 2, 10, 2, GetParam(), 111);
  const Eigen::MatrixXd audio = test::random_audio(av, 120, 112);
  const ConditionalModel model = *make_conditional_model(av);
  StreamingInversionOptions options;
  options.lag_frames = 2;
  options.history_frames = 20;
  const Eigen::MatrixXd raw = run_streaming(model, audio, options);
  options.em.smoothing_sigma_frames = 1.0;
  const Eigen::MatrixXd smoothed = run_streaming(model, audio, options);
  const Eigen::MatrixXd offline = smooth_track(raw.transpose(), 1.0).transpose();
  auto agreement = score_inversion(offline, smoothed);
  ASSERT_TRUE(agreement.ok());
  EXPECT_GT(agreement->acc, 0.98);
  EXPECT_GT((smoothed - raw).cwiseAbs().maxCoeff(), 1e-3) << "smoothing changed nothing";
  // Lag 0: frame t is out when frame t arrives, so it cannot depend on later audio.
  options.lag_frames = 0;
  const Eigen::MatrixXd full = run_streaming(model, audio, options);
  const Eigen::MatrixXd cut = run_streaming(model, audio.topRows(60), options);
  EXPECT_EQ(full.topRows(60), cut);
  EXPECT_GT((full - run_streaming(model, audio, StreamingInversionOptions{0, 20})).cwiseAbs().maxCoeff(), 1e-3)
      << "past-only smoothing changed nothing";
}

TEST(Streaming, RejectsNegativeLagAndWrongFrameSize) {
  const ConditionalModel model = *make_conditional_model(test::random_av_hmm(2, 1, 4, 2, CovarianceType::kFull, 1));
  StreamingInversionOptions options;
  options.lag_frames = -1;
  EXPECT_FALSE(StreamingInverter::Create(model, options).ok());
  options.lag_frames = 2;
  options.em.smoothing_sigma_frames = -1;
  EXPECT_NE(StreamingInverter::Create(model, options).message().find("smoothing"), std::string::npos);
  options.em.smoothing_sigma_frames = 0;
  auto inverter = StreamingInverter::Create(model, options);
  const Status wrong = inverter->accept(Eigen::VectorXd::Zero(3));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("streaming frame 0"), std::string::npos) << wrong.message();
}

}  // namespace
}  // namespace avhmm
