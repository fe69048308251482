// The acoustic conditions (core/avhmm/augment/): each checked against what the condition
// means physically — the SNR measured back, the spectrum's slope, the band's edges, the
// room's decay — and against a direct computation (convolution by the definition).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numeric>

#include "avhmm/augment/band_limit.h"
#include "avhmm/augment/condition.h"
#include "avhmm/augment/convolution.h"
#include "avhmm/augment/noise.h"
#include "avhmm/augment/room.h"
#include "avhmm/common/random.h"

namespace avhmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> sine(double hz, double rate, int n, double amplitude = 0.5) {
  std::vector<float> x(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = static_cast<float>(amplitude * std::sin(2 * kPi * hz * i / rate));
  return x;
}

// Mean power of x in [f0, f1) Hz by a direct DFT over the bins (an independent estimate).
double band_power(const std::vector<float>& x, double rate, double f0, double f1) {
  const int n = static_cast<int>(x.size());
  double sum = 0;
  for (int k = static_cast<int>(std::ceil(f0 * n / rate)); k < f1 * n / rate && k < n / 2; ++k) {
    std::complex<double> acc = 0;
    for (int i = 0; i < n; ++i) acc += static_cast<double>(x[static_cast<size_t>(i)]) * std::polar(1.0, -2 * kPi * k * i / n);
    sum += std::norm(acc);
  }
  return sum;
}

TEST(Convolution, EqualsTheDefinition) {
  Random random(3);
  std::vector<float> x(300);
  for (float& v : x) v = static_cast<float>(random.normal());
  std::vector<double> h(37);
  for (double& v : h) v = random.normal();
  for (int origin : {0, 18, 36}) {
    const std::vector<float> y = convolve(x, h, origin);
    ASSERT_EQ(y.size(), x.size());
    for (int n = 0; n < 300; ++n) {
      double direct = 0;
      for (int k = 0; k < 37; ++k) {
        const int i = n - k + origin;
        if (i >= 0 && i < 300) direct += h[static_cast<size_t>(k)] * x[static_cast<size_t>(i)];
      }
      EXPECT_NEAR(y[static_cast<size_t>(n)], direct, 1e-4) << "origin " << origin << " n " << n;
    }
  }
}

TEST(Noise, MixAtSnrMeasuresBack) {
  const std::vector<float> x = sine(440, 16000, 16000);
  const std::vector<float> noise = pink_noise(16000, 5);
  for (double snr : {-5.0, 0.0, 10.0, 20.0}) {
    auto y = mix_at_snr(x, noise, snr);
    ASSERT_TRUE(y.ok()) << y.message();
    std::vector<float> added(x.size());
    for (size_t i = 0; i < x.size(); ++i) added[i] = (*y)[i] - x[i];
    EXPECT_NEAR(10 * std::log10(mean_square(x) / mean_square(added)), snr, 1e-3);
  }
  EXPECT_FALSE(mix_at_snr(x, std::vector<float>(100, 0.1f), 10).ok());           // too short
  EXPECT_FALSE(mix_at_snr(x, std::vector<float>(16000, 0.0f), 10).ok());         // silent noise
  EXPECT_FALSE(mix_at_snr(x, noise, std::nan("")).ok());
}

TEST(Noise, PinkFallsThreeDecibelsPerOctave) {
  const double rate = 16000;
  const std::vector<float> p = pink_noise(8192, 11);
  EXPECT_NEAR(mean_square(p), 1.0, 1e-6);
  // Octaves 250-500, 500-1000, 1000-2000, 2000-4000 Hz: equal power per octave (1/f).
  std::vector<double> octave;
  for (double f = 250; f < 4000; f *= 2) octave.push_back(band_power(p, rate, f, 2 * f));
  for (size_t i = 1; i < octave.size(); ++i) EXPECT_NEAR(10 * std::log10(octave[i] / octave[i - 1]), 0.0, 1.0) << i;
  // White noise would gain 3 dB per octave: a clear margin.
  EXPECT_EQ(pink_noise(100, 11), pink_noise(100, 11));
  EXPECT_NE(pink_noise(100, 11), pink_noise(100, 12));
}

TEST(Noise, BabbleSumsDistinctVoicesAtUnitLevel) {
  const double rate = 8000;
  VoiceBank bank = {sine(200, rate, 8000, 0.1), sine(300, rate, 8000, 0.9), sine(500, rate, 2000, 0.3),
                    std::vector<float>(100, 0.5f)};  // the last is shorter than 0.5 s: skipped
  auto b = babble(bank, 3, 12000, 7, rate);
  ASSERT_TRUE(b.ok()) << b.message();
  EXPECT_EQ(b->size(), 12000u);
  EXPECT_NEAR(mean_square(*b), 1.0, 1e-5);
  EXPECT_FALSE(babble({}, 3, 100, 1, rate).ok());
  EXPECT_FALSE(babble(bank, 0, 100, 1, rate).ok());
  EXPECT_FALSE(babble({std::vector<float>(100, 0.5f)}, 2, 100, 1, rate).ok());
}

TEST(BandLimit, PassesTheBandAndStopsTheRest) {
  const double rate = 16000;
  for (double hz : {100.0, 1000.0, 3000.0, 5000.0}) {
    const std::vector<float> x = sine(hz, rate, 16000);
    auto y = band_limit(x, rate, 300, 3400);
    ASSERT_TRUE(y.ok()) << y.message();
    // Away from the ends (where the zero-phase filter sees zeros beyond the signal).
    const std::vector<float> mx(x.begin() + 1000, x.end() - 1000), my(y->begin() + 1000, y->end() - 1000);
    const double gain_db = 10 * std::log10(mean_square(my) / mean_square(mx));
    if (hz > 300 && hz < 3400) {
      EXPECT_NEAR(gain_db, 0.0, 0.1) << hz;
      double error = 0;  // zero phase: the passed tone is the tone itself
      for (size_t i = 0; i < mx.size(); ++i) error += (my[i] - mx[i]) * (my[i] - mx[i]);
      EXPECT_LT(error / mx.size(), 1e-4 * mean_square(mx)) << hz;
    } else {
      EXPECT_LT(gain_db, -60.0) << hz;
    }
  }
  EXPECT_FALSE(band_limit(sine(1, 8000, 10), 8000, 3400, 300).ok());
  EXPECT_FALSE(band_limit(sine(1, 8000, 10), 8000, 4500, 5000).ok());
}

TEST(Room, DecaysAtItsRt60WithItsDirectToReverberantRatio) {
  RoomOptions o;
  o.rt60_s = 0.6;
  o.drr_db = 3;
  o.sample_rate_hz = 16000;
  auto h = room_impulse_response(o);
  ASSERT_TRUE(h.ok()) << h.message();
  EXPECT_EQ(h->size(), 9600u);
  EXPECT_EQ((*h)[0], 1.0);
  const double tail = std::accumulate(h->begin() + 1, h->end(), 0.0, [](double a, double v) { return a + v * v; });
  EXPECT_NEAR(10 * std::log10(1.0 / tail), 3.0, 1e-9);
  // Energy in 50 ms windows falls 60 dB per RT60: fit the slope of the log energy.
  std::vector<double> t, e;
  for (int w = 1; w < 10; ++w) {
    double sum = 0;
    for (int i = w * 800; i < (w + 1) * 800; ++i) sum += (*h)[static_cast<size_t>(i)] * (*h)[static_cast<size_t>(i)];
    t.push_back((w + 0.5) * 0.05);
    e.push_back(10 * std::log10(sum));
  }
  const double tm = std::accumulate(t.begin(), t.end(), 0.0) / t.size(), em = std::accumulate(e.begin(), e.end(), 0.0) / e.size();
  double num = 0, den = 0;
  for (size_t i = 0; i < t.size(); ++i) num += (t[i] - tm) * (e[i] - em), den += (t[i] - tm) * (t[i] - tm);
  EXPECT_NEAR(num / den, -60.0 / 0.6, 8.0);  // dB per second
  // Reverberation keeps the level and the length.
  const std::vector<float> x = sine(440, 16000, 8000);
  auto y = reverberate(x, o);
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->size(), x.size());
  EXPECT_NEAR(mean_square(*y), mean_square(x), 1e-4);
  o.rt60_s = 5;
  EXPECT_FALSE(room_impulse_response(o).ok());
}

TEST(Condition, TextFormsRoundTripAndBadOnesNameTheProblem) {
  for (const char* text : {"clean", "pink:10", "babble:5", "babble:5:3", "room:0.5", "room:0.5:3", "phone", "band:100-2000",
                           "gain:-6", "dc:0.1"}) {
    auto c = parse_condition(text);
    ASSERT_TRUE(c.ok()) << text << ": " << c.message();
    EXPECT_EQ(condition_name(*c), text);
  }
  for (const char* text : {"pink", "pink:x", "room:9", "babble:10:0", "band:300", "opus:16", "", "pink:5..20"}) {
    auto c = parse_condition(text);
    EXPECT_FALSE(c.ok()) << text;
    if (!c.ok()) EXPECT_NE(c.message().find("condition"), std::string::npos) << c.message();
  }
  auto ranges = parse_condition_ranges("every-room");
  ASSERT_TRUE(ranges.ok()) << ranges.message();
  ASSERT_EQ(ranges->size(), 4u);
  EXPECT_EQ(condition_range_name((*ranges)[0]), "pink:5..20");
  EXPECT_EQ(condition_range_name((*ranges)[2]), "room:0.2..0.8");
  EXPECT_TRUE(needs_voices(*ranges));
  const AcousticCondition mid = draw_condition((*ranges)[1], 0.5);
  EXPECT_EQ(mid.kind, ConditionKind::kBabble);
  EXPECT_DOUBLE_EQ(mid.value, 10.0);
  EXPECT_FALSE(parse_condition_ranges("pink:20..5").ok());
}

TEST(Condition, ApplyIsSeededAndBabbleNeedsVoices) {
  const std::vector<float> x = sine(300, 16000, 4000);
  auto pink = *parse_condition("pink:10");
  auto a = apply_condition(x, 16000, pink, 1), b = apply_condition(x, 16000, pink, 1), c = apply_condition(x, 16000, pink, 2);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_NE(*a, *c);
  auto babble_10 = *parse_condition("babble:10");
  auto refused = apply_condition(x, 16000, babble_10, 1);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("voices"), std::string::npos) << refused.message();
  auto gain = apply_condition(x, 16000, *parse_condition("gain:-20"), 1);
  ASSERT_TRUE(gain.ok());
  EXPECT_NEAR(mean_square(*gain) / mean_square(x), 0.01, 1e-6);
}

}  // namespace
}  // namespace avhmm
