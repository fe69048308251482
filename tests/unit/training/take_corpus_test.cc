// take_to_corpus (the page's take → corpus rules) on a take built in the test: frame counts,
// the audio span on the clock (zeros outside the recording), the held-out split, the left-out
// sentences, the audio clock's drift against the wall clock, and errors naming the field. The whole rule set is compared with the page's JS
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

// Each press also on a wall clock that runs `wall_rate` times as fast as the take's audio
// clock, from 1000 s.
Take with_wall_clock(Take take, double wall_rate) {
  const double t0 = take.sentences.front().start_s;
  for (TakeSentence& s : take.sentences) {
    s.wall_start_s = 1000 + (s.start_s - t0) * wall_rate;
    s.wall_end_s = 1000 + (s.end_s - t0) * wall_rate;
  }
  return take;
}

TEST(TakeCorpus, ClockDriftIsTheAudioClocksRateAgainstTheWallClocksOverTheTake) {
  // 40 s of take on the audio clock; the wall clock saw 40 / 0.95 s: the audio fell 5 % behind.
  auto slow = take_to_corpus(with_wall_clock(make_take(40), 1 / 0.95));
  ASSERT_TRUE(slow.ok()) << slow.message();
  EXPECT_NEAR(slow->clock_drift, -0.05, 1e-12);
  EXPECT_TRUE(slow->in_sync);  // corrected: within the 15 % correction handles
  EXPECT_TRUE(slow->clock_corrected);
  EXPECT_EQ(slow->clock_pieces, 1);
  EXPECT_NEAR(slow->clock_shift_s, 40 / 0.95 - 40, 1e-9);  // at the last press
  EXPECT_TRUE(slow->enough);
  auto fast = take_to_corpus(with_wall_clock(make_take(40), 1 / 1.02));
  ASSERT_TRUE(fast.ok()) << fast.message();
  EXPECT_NEAR(fast->clock_drift, 0.02, 1e-12);
  EXPECT_TRUE(fast->in_sync);
  // Beyond what correction handles: refused.
  auto starved = take_to_corpus(with_wall_clock(make_take(40), 1 / 0.8));
  ASSERT_TRUE(starved.ok()) << starved.message();
  EXPECT_NEAR(starved->clock_drift, -0.2, 1e-12);
  EXPECT_FALSE(starved->in_sync);
  // The audio clock at 3 times the camera's: no drift explains it, even with a loose bound.
  TakeOptions loose;
  loose.max_clock_drift = 10;
  auto broken = take_to_corpus(with_wall_clock(make_take(40), 1 / 3.0), loose);
  ASSERT_TRUE(broken.ok()) << broken.message();
  EXPECT_FALSE(broken->in_sync);
  EXPECT_FALSE(broken->clock_corrected);
  TakeOptions strict;
  strict.max_clock_drift = 0.001;
  EXPECT_FALSE(take_to_corpus(with_wall_clock(make_take(40), 1 / 0.995), strict)->in_sync);
}

// A take whose microphone clock runs apart from the camera's: presses at wall times 1000 + s
// (1 s sentences back to back), the audio clock reading audio_at(w) at wall time w (audio_at
// increasing, audio_at(1000) = 5). The camera's clock is w + c, c = 5 − 1000 (take_corpus.h);
// frames every 40 ms on it with marks 100 + (camera time); the microphone heard
// content(camera time) = sin(2π 100 t) + 0.5 sin(2π 37 t), each sample labelled with the
// audio clock's reading when it was heard: sample label λ holds content(wall_at(λ) + c).
template <class AudioAt, class WallAt>
Take drifted_take(int sentences, AudioAt audio_at, WallAt wall_at) {
  const auto content = [](double t) { return std::sin(2 * M_PI * 100 * t) + 0.5 * std::sin(2 * M_PI * 37 * t); };
  const double c = 5 - 1000.0, rate = 8000;
  Take take;
  take.sample_rate_hz = rate;
  const double first = audio_at(1000.0 - 1), last = audio_at(1000.0 + sentences + 1);
  take.audio_start_frame = static_cast<std::int64_t>(std::floor(first * rate));
  for (std::int64_t f = take.audio_start_frame; f < static_cast<std::int64_t>(last * rate); ++f)
    take.samples.push_back(static_cast<float>(0.1 * content(wall_at(static_cast<double>(f) / rate) + c)));
  const int frames = 25 * sentences + 1;
  take.marks.resize(frames, 60);
  for (int f = 0; f < frames; ++f) {
    const double t = 5 + 0.04 * f;  // camera time
    take.frame_times_s.push_back(t);
    take.marks.row(f).setConstant(100 + t);
  }
  for (int s = 0; s < sentences; ++s) {
    const double w0 = 1000.0 + s, w1 = w0 + 1;
    take.sentences.push_back({"s" + std::to_string(s), "text", audio_at(w0), audio_at(w1), w0, w1});
  }
  return take;
}

// Each utterance's samples against the content on the camera's clock, and its faces against
// the marks: the largest errors over the take.
struct Misfit {
  double audio = 0, faces = 0;
};
Misfit misfit(const TakeCorpus& c) {
  Misfit m;
  for (size_t u = 0; u < c.corpus.utterances.size(); ++u) {
    const TrainingUtterance& x = c.corpus.utterances[u];
    const double start = 5 + static_cast<double>(u);  // camera time of the sentence's start
    for (size_t i = 0; i < x.samples.size(); ++i) {
      const double t = std::llround(start * 8000) / 8000.0 + static_cast<double>(i) / 8000;
      m.audio = std::max(m.audio, std::abs(x.samples[i] - 0.1 * (std::sin(2 * M_PI * 100 * t) + 0.5 * std::sin(2 * M_PI * 37 * t))));
    }
    for (Eigen::Index k = 0; k < x.faces.rows(); ++k) m.faces = std::max(m.faces, std::abs(x.faces(k, 0) - (100 + start + k * 0.04)));
  }
  return m;
}

TEST(TakeCorpus, ADriftingAudioClockIsPutOnTheCamerasClock) {
  for (const double rate : {0.95, 1.05}) {  // the audio clock 5 % slow, 5 % fast
    const Take take = drifted_take(
        40, [&](double w) { return 5 + (w - 1000) * rate; }, [&](double a) { return 1000 + (a - 5) / rate; });
    auto c = take_to_corpus(take);
    ASSERT_TRUE(c.ok()) << c.message();
    ASSERT_EQ(c->corpus.utterances.size(), 40u);
    EXPECT_NEAR(c->clock_drift, rate - 1, 1e-12);
    EXPECT_TRUE(c->clock_corrected && c->in_sync);
    EXPECT_EQ(c->clock_pieces, 1);
    for (const TrainingUtterance& u : c->corpus.utterances) ASSERT_EQ(u.samples.size(), 8000u);  // 1 s on the camera's clock
    const Misfit m = misfit(*c);
    EXPECT_LT(m.audio, 1e-3) << "rate " << rate;  // of 0.15 full scale
    EXPECT_LT(m.faces, 1e-9) << "rate " << rate;
    // Without the wall times the same take is cut on the audio clock: the sound is far off
    // (the check above can fail).
    Take unpaired = take;
    for (TakeSentence& s : unpaired.sentences) s.wall_start_s = s.wall_end_s = NAN;
    EXPECT_GT(misfit(*take_to_corpus(unpaired)).audio, 0.05) << "rate " << rate;
  }
}

TEST(TakeCorpus, ADriftThatChangesIsCorrectedPieceByPiece) {
  // In step for 20 s, then the audio clock 6 % slow (the machine got busy).
  const auto audio_at = [](double w) { return w < 1020 ? 5 + (w - 1000) : 25 + (w - 1020) * 0.94; };
  const auto wall_at = [](double a) { return a < 25 ? 1000 + (a - 5) : 1020 + (a - 25) / 0.94; };
  auto c = take_to_corpus(drifted_take(40, audio_at, wall_at));
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c->clock_pieces, 2);
  EXPECT_NEAR(c->clock_shift_s, 20 * 0.06, 1e-9);
  const Misfit m = misfit(*c);
  EXPECT_LT(m.audio, 1e-3);
  EXPECT_LT(m.faces, 1e-9);
  // One ratio over the whole take would leave the middle 0.6 s out.
  TakeOptions one_piece;
  one_piece.drift_tolerance_s = 10;
  auto single = take_to_corpus(drifted_take(40, audio_at, wall_at), one_piece);
  ASSERT_TRUE(single.ok()) << single.message();
  EXPECT_EQ(single->clock_pieces, 1);
  EXPECT_GT(misfit(*single).audio, 0.05);
}

TEST(TakeCorpus, ClockDriftIsNotJudgedWithoutWallTimesOrOverAShortTake) {
  auto none = take_to_corpus(make_take(40));  // a session saved before the wall times
  ASSERT_TRUE(none.ok()) << none.message();
  EXPECT_TRUE(std::isnan(none->clock_drift));
  EXPECT_TRUE(none->in_sync);
  // 6 s on the audio clock, 9 s on the wall clock (a drift of −33 %), but under
  // min_drift_span_s (10 s), where a press read to ~10 ms is 0.2 %: not judged.
  auto short_take = take_to_corpus(with_wall_clock(make_take(6), 1.5));
  ASSERT_TRUE(short_take.ok()) << short_take.message();
  EXPECT_TRUE(std::isnan(short_take->clock_drift));
  EXPECT_TRUE(short_take->in_sync);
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
  take = with_wall_clock(make_take(3), 1);
  take.sentences[1].wall_end_s = NAN;
  EXPECT_NE(take_to_corpus(take).message().find("sentence 1 (s1): wall-clock span"), std::string::npos);
  take = with_wall_clock(make_take(3), 1);
  take.sentences[2].wall_start_s = take.sentences[2].wall_end_s = NAN;
  EXPECT_NE(take_to_corpus(take).message().find("on every sentence or none"), std::string::npos);
  take = with_wall_clock(make_take(3), 1);
  std::swap(take.sentences[0].wall_start_s, take.sentences[0].wall_end_s);
  EXPECT_NE(take_to_corpus(take).message().find("end >= start (or neither)"), std::string::npos);
  TakeOptions drift;
  drift.max_clock_drift = -1;
  EXPECT_NE(take_to_corpus(make_take(2), drift).message().find("max clock drift -1"), std::string::npos);
  TakeOptions tolerance;
  tolerance.drift_tolerance_s = 0;
  EXPECT_NE(take_to_corpus(make_take(2), tolerance).message().find("drift tolerance 0"), std::string::npos);
  take = with_wall_clock(make_take(40), 1);
  take.sentences[20].start_s = 10, take.sentences[20].end_s = 10.5;  // the audio clock ran back 14 s
  EXPECT_NE(take_to_corpus(take).message().find("expected the audio times to rise with the wall times"), std::string::npos);
  TakeOptions options;
  options.min_face_fraction = 2;
  EXPECT_NE(take_to_corpus(make_take(2), options).message().find("min face fraction 2"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
