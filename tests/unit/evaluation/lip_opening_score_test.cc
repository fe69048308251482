// The lip-opening score in the core (evaluation/lip_opening_score.h) on an in-memory corpus
// made here and the shipped default model: the measured opening is the lip-midpoint distance
// resampled linearly to the model's frame times (checked against the closed form of the
// marks), the estimated one is that distance on lip_sync_offline's faces (computed here from
// the model's mark names), r and level_r are Pearson's r over the finite frames (computed
// here), a rescore at an offset shifts the audio-side tracks, and a corpus without lip
// midpoints, an audio-only one and a head reference for other marks are handled as documented.
#include "avhmm/evaluation/lip_opening_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "avhmm/io/model_file.h"

namespace avhmm {
namespace {

constexpr double kCorpusFps = 10, kAudioRate = 16000, kSeconds = 3;

double opening_at(double f) { return 5 + 3 * std::sin(0.5 * f); }  // at corpus frame f

// One utterance: lip marks `upper`, `lower` (x = 0, y = 10 and 10 + opening) at 10 fps and
// audio whose loudness follows the opening.
TrainingCorpus corpus_with(const std::string& upper, const std::string& lower) {
  TrainingCorpus corpus;
  corpus.name = "lips";
  corpus.layout.frame_rate_hz = kCorpusFps;
  corpus.layout.marks.names = {upper, lower};
  corpus.layout.marks.dim = 2;
  TrainingUtterance u;
  u.id = "u1";
  u.sample_rate_hz = kAudioRate;
  const int frames = static_cast<int>(kCorpusFps * kSeconds);
  u.faces = Eigen::MatrixXd::Zero(frames, 4);  // x_upper, x_lower, y_upper, y_lower
  for (int f = 0; f < frames; ++f) u.faces(f, 2) = 10, u.faces(f, 3) = 10 + opening_at(f);
  for (int n = 0; n < kAudioRate * kSeconds; ++n) {
    const double t = n / kAudioRate;
    u.samples.push_back(static_cast<float>(0.02 * opening_at(t * kCorpusFps) * std::sin(2 * M_PI * 220 * t)));
  }
  corpus.utterances.push_back(u);
  return corpus;
}

// Pearson's r over the frames where both are finite, written out.
double pearson(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  std::vector<double> x, y;
  for (Eigen::Index t = 0; t < a.size(); ++t)
    if (std::isfinite(a(t)) && std::isfinite(b(t))) x.push_back(a(t)), y.push_back(b(t));
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i] / x.size(), my += y[i] / y.size();
  double xy = 0, xx = 0, yy = 0;
  for (size_t i = 0; i < x.size(); ++i)
    xy += (x[i] - mx) * (y[i] - my), xx += (x[i] - mx) * (x[i] - mx), yy += (y[i] - my) * (y[i] - my);
  return xy / std::sqrt(xx * yy);
}

class LipOpeningScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = io::read_model_file(std::string(AVHMM_SOURCE_DIR) + "/models/default.json");
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    model = std::move(loaded).value();
  }
  CorpusFeatures features_of(const TrainingCorpus& corpus) {
    auto features = corpus_features(corpus, {0}, model.mfcc, lip_opening_head_reference(model, corpus.layout));
    EXPECT_TRUE(features.ok()) << features.message();
    return features.ok() ? std::move(features).value() : CorpusFeatures{};
  }
  Model model;
};

TEST_F(LipOpeningScoreTest, TracksAndRAreWhatTheHeaderSays) {
  const TrainingCorpus corpus = corpus_with("upper_lip_inner_mid", "lower_lip_inner_mid");
  EXPECT_EQ(lip_opening_head_reference(model, corpus.layout), nullptr);  // other marks: the corpus's own reference
  const CorpusFeatures features = features_of(corpus);
  const LipOpeningScoreOptions options{OfflineLipSyncOptions::ForModel(model)};
  auto score = score_lip_opening(model, features, options);
  ASSERT_TRUE(score.ok()) << score.message();
  EXPECT_TRUE(score->measured_inner);
  ASSERT_EQ(score->utterances.size(), 1u);
  const UtteranceLipOpening& u = score->utterances[0];
  EXPECT_EQ(u.id, "u1");

  // The estimated opening: the distance of the model's lip midpoints on the offline faces.
  auto track = lip_sync_offline(model, corpus.utterances[0].samples.data(), corpus.utterances[0].samples.size(),
                                kAudioRate, options.inversion);
  ASSERT_TRUE(track.ok()) << track.message();
  const Eigen::Index frames = track->faces.rows();
  ASSERT_EQ(u.estimated.size(), frames);
  ASSERT_EQ(u.measured.size(), frames);
  ASSERT_EQ(u.level.size(), frames);
  const int P = model.basis.marks.num_marks();
  EXPECT_TRUE(score->estimated_inner);  // the shipped model maps FPs 2.2, 2.3 to these marks
  const int upper = model.basis.marks.find("upper_lip_inner_mid");
  const int lower = model.basis.marks.find("lower_lip_inner_mid");
  ASSERT_GE(upper, 0);
  ASSERT_GE(lower, 0);
  int finite = 0;
  for (Eigen::Index t = 0; t < frames; ++t) {
    const double dx = track->faces(t, upper) - track->faces(t, lower);
    const double dy = track->faces(t, P + upper) - track->faces(t, P + lower);
    EXPECT_NEAR(u.estimated(t), std::hypot(dx, dy), 1e-9) << "frame " << t;
    // The measured opening at t / 25 s: linear between the corpus's 10 fps frames, NaN past the last.
    const double f = t / model.mfcc.frame_rate_hz * kCorpusFps;
    const int i = static_cast<int>(std::floor(f + 1e-9));
    if (i + 1 < kCorpusFps * kSeconds || std::abs(f - i) < 1e-9) {
      const double w = f - i;
      EXPECT_NEAR(u.measured(t), w < 1e-9 ? opening_at(i) : (1 - w) * opening_at(i) + w * opening_at(i + 1), 1e-12)
          << "frame " << t;
      ++finite;
    } else {
      EXPECT_TRUE(std::isnan(u.measured(t))) << "frame " << t << " is past the last mark frame";
    }
    EXPECT_EQ(u.level(t), features.utterances[0].level(t));
  }
  EXPECT_EQ(u.frames, finite);
  EXPECT_NEAR(u.r, pearson(u.estimated, u.measured), 1e-12);
  EXPECT_NEAR(u.level_r, pearson(u.level, u.measured), 1e-12);
  EXPECT_GT(u.level_r, 0.9);  // this audio is loud exactly when the mouth is open
  EXPECT_EQ(score->scored, 1);
  EXPECT_EQ(score->mean_r, u.r);
  EXPECT_EQ(score->mean_level_r, u.level_r);

  // At an offset of k frames: the audio-side tracks at t + k against the measured opening at t.
  for (const int k : {3, -4}) {
    LipOpeningScore shifted = *score;
    ASSERT_TRUE(rescore_lip_opening(&shifted, k).ok());
    const Eigen::Index n = frames - std::abs(k);
    const Eigen::VectorXd measured = u.measured.segment(k > 0 ? 0 : -k, n);
    const Eigen::VectorXd estimated = u.estimated.segment(k > 0 ? k : 0, n), level = u.level.segment(k > 0 ? k : 0, n);
    EXPECT_NEAR(shifted.utterances[0].r, pearson(estimated, measured), 1e-12) << "k " << k;
    EXPECT_NEAR(shifted.utterances[0].level_r, pearson(level, measured), 1e-12) << "k " << k;
    EXPECT_EQ(shifted.mean_r, shifted.utterances[0].r);
  }
  // Rescoring at 0 gives back the first score.
  LipOpeningScore back = *score;
  ASSERT_TRUE(rescore_lip_opening(&back, 5).ok());
  ASSERT_TRUE(rescore_lip_opening(&back, 0).ok());
  EXPECT_EQ(back.mean_r, score->mean_r);
  EXPECT_EQ(back.utterances[0].frames, u.frames);
}

TEST_F(LipOpeningScoreTest, TheModelsOwnMarksTakeItsHeadReference) {
  CorpusLayout layout;
  layout.marks = model.basis.marks;
  EXPECT_EQ(lip_opening_head_reference(model, layout), &model.basis.head);
  layout.marks.dim = 3;
  EXPECT_EQ(lip_opening_head_reference(model, layout), nullptr);
}

TEST_F(LipOpeningScoreTest, ACorpusWithoutLipMidpointsOrMarksNamesWhatIsMissing) {
  const TrainingCorpus corpus = corpus_with("p1", "p2");
  auto marks = corpus_lip_opening_marks(corpus.name, corpus.layout);
  ASSERT_FALSE(marks.ok());
  EXPECT_NE(marks.message().find("corpus lips: no lip opening"), std::string::npos) << marks.message();
  EXPECT_NE(marks.message().find("2.2 upper_lip_inner_mid"), std::string::npos) << marks.message();
  auto score = score_lip_opening(model, features_of(corpus), {});
  ASSERT_FALSE(score.ok());
  EXPECT_EQ(score.message(), marks.message());
  // The same marks named as feature points are found.
  TrainingCorpus named = corpus;
  named.layout.feature_points = {{"p1", "8.1"}, {"p2", "8.2"}};
  auto outer = corpus_lip_opening_marks(named.name, named.layout);
  ASSERT_TRUE(outer.ok()) << outer.message();
  EXPECT_FALSE(outer->inner);
  CorpusLayout audio_only;
  audio_only.audio_only = true;
  auto none = corpus_lip_opening_marks("speech", audio_only);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.message(), "corpus speech is audio-only: the lip opening needs lip marks");
}

TEST_F(LipOpeningScoreTest, AStillMouthCannotBeScored) {
  TrainingCorpus corpus = corpus_with("upper_lip_inner_mid", "lower_lip_inner_mid");
  corpus.utterances[0].faces.col(3).setConstant(15);  // the lower lip never moves
  auto score = score_lip_opening(model, features_of(corpus), {});
  ASSERT_FALSE(score.ok());
  EXPECT_EQ(score.message(), "corpus lips: no utterance could be scored (still mouths?)");
}

}  // namespace
}  // namespace avhmm
