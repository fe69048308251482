// take_to_corpus (the page's take → corpus rules) on a take built in the test: frame counts,
// the audio span on the clock (zeros outside the recording), the held-out split, the left-out
// sentences, and errors naming the field. The whole rule set is compared with the page's JS
// it replaced in tests/wasm/take_session.test.mjs, and through `corpus import session` in
// tests/unit/corpus/session_import_test.cc.
#include "avhmm/training/take_corpus.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avhmm {
namespace {

// Frames every 40 ms from t0 with a face (every mark at (100 + t, 50 − t)); `sentences` of 1 s
// back to back from t0; audio 100 Hz sine at 8 kHz starting at `audio_start_s`.
Take make_take(int sentences, double t0 = 5, double audio_start_s = 5) {
  Take take;
  take.sample_rate_hz = 8000;
  take.audio_start_frame = static_cast<std::int64_t>(audio_start_s * 8000);
  for (int i = 0; i < 8000 * sentences; ++i) take.samples.push_back(static_cast<float>(0.1 * std::sin(0.08 * i)));
  const int frames = 25 * sentences + 1;
  take.marks.resize(frames, 60);
  for (int f = 0; f < frames; ++f) {
    const double t = t0 + 0.04 * f;
    take.frame_times_s.push_back(t);
    take.marks.row(f).head(30).setConstant(100 + t);
    take.marks.row(f).tail(30).setConstant(50 - t);
  }
  for (int s = 0; s < sentences; ++s) take.sentences.push_back({"s" + std::to_string(s), "text", t0 + s, t0 + s + 1});
  return take;
}

TEST(TakeCorpus, OneUtterancePerSentenceOnTheGrid) {
  const Take take = make_take(6);
  auto c = take_to_corpus(take);
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->corpus.utterances.size(), 6u);
  EXPECT_EQ(c->held_out, 1);  // max(1, round(0.2 · 6))
  EXPECT_DOUBLE_EQ(c->seconds, 6);
  EXPECT_FALSE(c->enough);  // 6 s < 30 s
  const TrainingUtterance& u = c->corpus.utterances[2];
  EXPECT_EQ(u.faces.rows(), 25);
  EXPECT_NEAR(u.faces(10, 0), 100 + 7 + 0.4, 1e-9);
  EXPECT_EQ(u.samples.size(), 8000u);
  EXPECT_EQ(u.samples[0], take.samples[16000]);
  EXPECT_EQ(u.neutral_frames.size(), 6u);
  EXPECT_EQ(c->corpus.layout.marks.names.size(), 30u);
  EXPECT_EQ(c->corpus.layout.neutral.method, NeutralMethod::kUtteranceFrames);
}

TEST(TakeCorpus, AudioOutsideTheRecordingIsSilenceAndFacelessSentencesAreLeftOut) {
  Take take = make_take(3, 5, 5.5);  // the first 0.5 s of s0 were not recorded
  for (int f = 50; f < take.marks.rows(); ++f) take.marks.row(f).setConstant(NAN);  // no face in s2
  auto c = take_to_corpus(take);
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->corpus.utterances.size(), 2u);
  EXPECT_EQ(c->left, std::vector<std::string>{"s2"});
  const auto& s0 = c->corpus.utterances[0].samples;
  EXPECT_EQ(s0[3999], 0.0f);
  EXPECT_EQ(s0[4000], take.samples[0]);
}

TEST(TakeCorpus, ErrorsNameTheField) {
  Take take = make_take(2);
  take.frame_times_s[3] = take.frame_times_s[2];
  EXPECT_NE(take_to_corpus(take).message().find("frame 3"), std::string::npos);
  take = make_take(2);
  take.sentences[1].id = "s0";
  EXPECT_NE(take_to_corpus(take).message().find("appears twice"), std::string::npos);
  take = make_take(2);
  take.marks.conservativeResize(Eigen::NoChange, 59);
  EXPECT_NE(take_to_corpus(take).message().find("expected one row of 60"), std::string::npos);
  TakeOptions options;
  options.min_face_fraction = 2;
  EXPECT_NE(take_to_corpus(make_take(2), options).message().find("min face fraction 2"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
