// MFCC framing, streaming == offline (bit for bit, any block sizes), and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "avhmm/frontend/mfcc.h"

namespace avhmm {
namespace {

std::vector<float> noise_signal(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = g(rng) * (0.5f + 0.5f * std::sin(0.001f * i));
  return x;
}

TEST(MfccFraming, FrameCountAndCentres) {
  Result<MfccFraming> f = make_framing(MfccOptions{});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->hop_samples, 367.5);
  EXPECT_EQ(f->window_length, 735);
  EXPECT_EQ(f->fft_length, 1024);
  // T = ceil(n · 30 / 11025): frames whose centre t·367.5 lies inside the signal.
  EXPECT_EQ(f->num_frames(0), 0);
  EXPECT_EQ(f->num_frames(1), 1);
  EXPECT_EQ(f->num_frames(367), 1);
  EXPECT_EQ(f->num_frames(368), 2);
  EXPECT_EQ(f->num_frames(735), 2);
  EXPECT_EQ(f->num_frames(736), 3);
  EXPECT_EQ(f->num_frames(661500), 1800);  // 60 s → 1800 frames, as 60 s of 30 fps video
  // Window midpoint s_t + (W-1)/2 is the sample nearest t·hop (ties to the earlier one).
  EXPECT_EQ(f->first_sample(0), -367);
  EXPECT_EQ(f->first_sample(1), 0);
  EXPECT_EQ(f->first_sample(2), 368);
  MfccOptions o44;
  o44.sample_rate_hz = 44100;
  Result<MfccFraming> g = make_framing(o44);
  EXPECT_EQ(g->window_length, 2940);
  EXPECT_EQ(g->fft_length, 4096);
  EXPECT_EQ(g->num_frames(44100 * 2), 60);
}

// An impulse at t/30 s lands at the peak of frame t's window, at 11025 and 48000 Hz alike.
TEST(MfccFraming, FrameTIsCentredOnTOverFrameRate) {
  for (double fs : {11025.0, 48000.0}) {
    MfccOptions o;
    o.sample_rate_hz = fs;
    o.include_c0 = true;
    o.preemphasis = 0;
    o.energy_floor = 1e-12;
    const size_t n = static_cast<size_t>(fs);  // 1 s
    std::vector<float> x(n, 0.0f);
    x[static_cast<size_t>(std::lround(10.0 / 30.0 * fs))] = 0.5f;
    Result<Eigen::MatrixXd> c = compute_mfcc(x.data(), n, o);
    ASSERT_TRUE(c.ok()) << c.message();
    Eigen::Index best;
    c->col(0).maxCoeff(&best);
    EXPECT_EQ(best, 10) << fs;
  }
}

struct StreamCase {
  double rate;
  double dither;
  double window_s = 0;  // 0: two hops; shorter than one hop: frames skip samples (the buffer drops what no frame reads)
};

class MfccStreamTest : public ::testing::TestWithParam<StreamCase> {};

TEST_P(MfccStreamTest, AnyBlockSizesGiveOfflineFramesBitForBit) {
  MfccOptions o;
  o.sample_rate_hz = GetParam().rate;
  o.dither = GetParam().dither;
  o.dither_seed = 7;
  o.include_c0 = true;
  o.window_length_s = GetParam().window_s;
  const std::vector<float> x = noise_signal(static_cast<size_t>(1.7 * o.sample_rate_hz) + 13, 1);
  Result<Eigen::MatrixXd> offline = compute_mfcc(x.data(), x.size(), o);
  ASSERT_TRUE(offline.ok()) << offline.message();
  const Eigen::Index T = offline->rows(), C = offline->cols();

  std::mt19937 rng(3);
  for (int block : {1, 128, 367, 4096, -1}) {  // -1: random sizes 1..5000
    Result<MfccStream> stream = MfccStream::Create(o);
    ASSERT_TRUE(stream.ok());
    Eigen::MatrixXd got(T, C);
    Eigen::Index t = 0;
    Eigen::VectorXd frame(C);
    auto drain = [&](bool all) {
      // Take frames irregularly so the ready queue also has to keep some.
      while (stream->frames_ready() > (all ? 0u : rng() % 3)) {
        ASSERT_EQ(stream->first_ready_frame(), t);
        ASSERT_TRUE(stream->pop_frame(frame));
        ASSERT_LT(t, T);
        got.row(t++) = frame.transpose();
      }
    };
    size_t pos = 0;
    while (pos < x.size()) {
      const size_t k = std::min(x.size() - pos, static_cast<size_t>(block > 0 ? block : 1 + rng() % 5000));
      ASSERT_TRUE(stream->accept(x.data() + pos, k).ok());
      pos += k;
      drain(false);
    }
    ASSERT_TRUE(stream->finish().ok());
    drain(true);
    ASSERT_EQ(t, T) << "block " << block;
    EXPECT_EQ(std::memcmp(got.data(), offline->data(), sizeof(double) * T * C), 0) << "block " << block;
  }
}

INSTANTIATE_TEST_SUITE_P(Rates, MfccStreamTest,
                         ::testing::Values(StreamCase{11025, 0}, StreamCase{44100, 0}, StreamCase{48000, 1.0},
                                           StreamCase{16000, 0, 0.02}));

TEST(MfccStream, LatencyIsHalfAWindow) {
  Result<MfccStream> s = MfccStream::Create(MfccOptions{});
  std::vector<float> x(368, 0.1f);
  ASSERT_TRUE(s->accept(x.data(), 367).ok());
  EXPECT_EQ(s->frames_ready(), 0u);  // frame 0 spans samples -367..367
  ASSERT_TRUE(s->accept(x.data(), 1).ok());
  EXPECT_EQ(s->frames_ready(), 1u);
  s->reset();
  EXPECT_EQ(s->frames_ready(), 0u);
  EXPECT_EQ(s->samples_accepted(), 0);
}

TEST(MfccBadInput, ClearErrors) {
  MfccOptions o;
  std::vector<float> x(2000, 0.0f);
  Result<Eigen::MatrixXd> empty = compute_mfcc(x.data(), 0, o);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.message().find("empty signal"), std::string::npos) << empty.message();

  x[5] = std::numeric_limits<float>::quiet_NaN();
  Result<Eigen::MatrixXd> nan = compute_mfcc(x.data(), x.size(), o);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.message().find("sample 5 is NaN"), std::string::npos) << nan.message();
  x[5] = 0;
  x[1999] = -std::numeric_limits<float>::infinity();
  Result<Eigen::MatrixXd> inf = compute_mfcc(x.data(), x.size(), o);
  ASSERT_FALSE(inf.ok());
  EXPECT_NE(inf.message().find("sample 1999 is Inf"), std::string::npos) << inf.message();

  Result<MfccStream> s = MfccStream::Create(o);
  Status st = s->accept(x.data(), x.size());
  EXPECT_NE(st.message().find("sample 1999 is Inf"), std::string::npos) << st.message();
  EXPECT_EQ(s->samples_accepted(), 0);  // nothing consumed
  Status fin = s->finish();
  EXPECT_NE(fin.message().find("empty signal"), std::string::npos) << fin.message();
  ASSERT_TRUE(s->accept(x.data(), 10).ok());
  ASSERT_TRUE(s->finish().ok());
  EXPECT_NE(s->accept(x.data(), 10).message().find("after finish"), std::string::npos);

  MfccOptions low_rate;
  low_rate.sample_rate_hz = 8000;  // default top edge 5512.5 Hz is above its Nyquist
  Status r = validate(low_rate);
  EXPECT_NE(r.message().find("sample_rate_hz 8000 is below twice high_freq_hz 5512.5"), std::string::npos)
      << r.message();
  low_rate.high_freq_hz = 4000;
  EXPECT_TRUE(validate(low_rate).ok());
  low_rate.sample_rate_hz = 4000;
  EXPECT_NE(compute_mfcc(x.data(), 10, low_rate).message().find("sample_rate_hz 4000"), std::string::npos);

  MfccOptions bad;
  bad.num_ceps = 26;
  EXPECT_NE(validate(bad).message().find("num_ceps 26"), std::string::npos);
  bad = MfccOptions{};
  bad.frame_rate_hz = 0;
  EXPECT_NE(validate(bad).message().find("frame_rate_hz 0"), std::string::npos);
  bad = MfccOptions{};
  bad.window_length_s = 256 / 11025.0;  // FFT bins 43 Hz apart
  bad.num_mel_bins = 100;                // the lowest filters are ~30 Hz wide
  Result<MfccComputer> narrow = MfccComputer::Create(bad);
  ASSERT_FALSE(narrow.ok());
  EXPECT_NE(narrow.message().find("covers no FFT bin"), std::string::npos) << narrow.message();
}

// Linear VTLN: warping the filterbank by α reads the samples as if they had been recorded
// at α·fs, so (HTK mode, the same window and FFT in samples) it must equal the unwarped
// analysis of the same samples declared at α·fs with α times the frame rate.
TEST(MfccWarp, WarpingByAlphaEqualsReadingTheSamplesAtAlphaTimesTheRate) {
  const std::vector<float> x = noise_signal(16000, 7);
  for (double alpha : {0.875, 1.125}) {  // exact in binary, so α·fs and α·25 are too
    MfccOptions warped;
    warped.sample_rate_hz = 16000;
    warped.frame_rate_hz = 25;
    warped.window_length_s = 1280.0 / 16000;
    warped.fft_length = 2048;
    warped.reference_sample_rate_hz = 0;
    warped.include_c0 = true;
    warped.warp_factor = alpha;
    MfccOptions declared = warped;
    declared.warp_factor = 1;
    declared.sample_rate_hz = 16000 * alpha;
    declared.frame_rate_hz = 25 * alpha;
    declared.window_length_s = 1280.0 / declared.sample_rate_hz;
    auto a = compute_mfcc(x.data(), x.size(), warped);
    auto b = compute_mfcc(x.data(), x.size(), declared);
    ASSERT_TRUE(a.ok()) << a.message();
    ASSERT_TRUE(b.ok()) << b.message();
    ASSERT_EQ(a->rows(), b->rows());
    EXPECT_LT((*a - *b).cwiseAbs().maxCoeff(), 1e-9) << "alpha " << alpha;
    MfccOptions plain = warped;
    plain.warp_factor = 1;
    auto c = compute_mfcc(x.data(), x.size(), plain);
    ASSERT_TRUE(c.ok());
    EXPECT_GT((*a - *c).cwiseAbs().maxCoeff(), 0.1) << "the warp changes the features";
  }
  MfccOptions bad;  // 11025 Hz: Nyquist 5512.5, the top edge 5512.5 / 0.9 above it
  bad.warp_factor = 0.9;
  const Status s = validate(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("warp_factor 0.9"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("Nyquist"), std::string::npos) << s.message();
}

// A model's front end applied to 8 kHz audio (accept_band_limited_input): the input is read at
// twice its rate (rate_doubler.h), so every filter sees what it would see at 16 kHz, those above
// 4 kHz the analysis window's leakage. Independent expectation: the same band-limited sound (a
// vowel-like harmonic tone, all of it below 3 kHz) computed at 8 and at 16 kHz gives nearly the
// same cepstra, every one of them; read at 8 kHz with the floor above Nyquist the higher
// cepstra would differ by what the 16 kHz window leaks there.
TEST(Mfcc, BandLimitedInputIsReadAtTwiceItsRate) {
  const auto tone = [](double rate) {
    std::vector<float> x(static_cast<size_t>(2 * rate));
    for (size_t i = 0; i < x.size(); ++i) {
      // Harmonics of 120 Hz up to 3 kHz under a moving formant-like envelope.
      const double t = static_cast<double>(i) / rate, formant = 700 + 500 * std::sin(2 * M_PI * 1.5 * t);
      double v = 0;
      for (int h = 1; h * 120 <= 3000; ++h) v += std::sin(2 * M_PI * h * 120 * t) / (1 + std::pow((h * 120 - formant) / 300, 2));
      x[i] = static_cast<float>(0.1 * v * (0.6 + 0.4 * std::sin(2 * M_PI * 3 * t)));
    }
    return x;
  };
  MfccOptions o;
  o.frame_rate_hz = 25;
  o.include_c0 = true;
  o.sample_rate_hz = 8000;
  const std::vector<float> x8 = tone(8000), x16 = tone(16000);
  EXPECT_FALSE(compute_mfcc(x8.data(), x8.size(), o).ok());  // refused unless asked for
  o.accept_band_limited_input = true;
  Result<Eigen::MatrixXd> at8 = compute_mfcc(x8.data(), x8.size(), o);
  ASSERT_TRUE(at8.ok()) << at8.message();
  o.sample_rate_hz = 16000;
  Result<Eigen::MatrixXd> at16 = compute_mfcc(x16.data(), x16.size(), o);
  ASSERT_TRUE(at16.ok()) << at16.message();
  ASSERT_EQ(at8->rows(), at16->rows());
  ASSERT_TRUE(at8->allFinite());
  for (int c = 0; c < at8->cols(); ++c) {
    const Eigen::VectorXd a = at8->col(c).array() - at8->col(c).mean(), b = at16->col(c).array() - at16->col(c).mean();
    const double r = a.dot(b) / std::sqrt(a.squaredNorm() * b.squaredNorm());
    EXPECT_GT(r, 0.95) << "column " << c;  // 0.96..1.00 seen
    // The same level too: the mean differs by less than a tenth of the cepstrum's spread.
    EXPECT_LT(std::abs(at8->col(c).mean() - at16->col(c).mean()), 0.1 * std::sqrt(b.squaredNorm() / b.size()) + 0.05)
        << "column " << c;
  }
  // The stream reads it the same way: the offline frames bit for bit.
  o.sample_rate_hz = 8000;
  auto stream = MfccStream::Create(o);
  ASSERT_TRUE(stream.ok()) << stream.message();
  for (size_t i = 0; i < x8.size(); i += 333) ASSERT_TRUE(stream->accept(x8.data() + i, std::min<size_t>(333, x8.size() - i)).ok());
  ASSERT_TRUE(stream->finish().ok());
  ASSERT_EQ(static_cast<Eigen::Index>(stream->frames_ready()), at8->rows());
  EXPECT_EQ(stream->samples_accepted(), static_cast<int64_t>(x8.size()));
  for (Eigen::Index t = 0; t < at8->rows(); ++t) ASSERT_EQ(stream->frame(static_cast<size_t>(t)), at8->row(t).transpose()) << t;
  // A Nyquist frequency below 0.7 of the top edge (4000 Hz of 6000) would leave too little: refused.
  o.sample_rate_hz = 8000;
  o.high_freq_hz = 6000;
  Status low = validate(o);
  EXPECT_NE(low.message().find("below 1.4 times high_freq_hz"), std::string::npos) << low.message();
}

}  // namespace
}  // namespace avhmm
