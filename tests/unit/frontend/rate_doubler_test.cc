// The rate doubler against independent expectations: a band-limited tone doubled is the same
// tone sampled at twice the rate; the stream gives the offline numbers at any block size;
// 2N samples for N; bad options refused.
#include "avhmm/frontend/rate_doubler.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avhmm {
namespace {

std::vector<float> tones(double rate, size_t n) {
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = i / rate;
    x[i] = static_cast<float>(0.4 * std::sin(2 * M_PI * 440 * t) + 0.3 * std::sin(2 * M_PI * 2500 * t + 1) +
                              0.2 * std::cos(2 * M_PI * 3000 * t));
  }
  return x;
}

TEST(RateDoubler, ABandLimitedToneDoubledIsTheToneAtTwiceTheRate) {
  const std::vector<float> x8 = tones(8000, 4000), x16 = tones(16000, 8000);
  auto y = double_rate(x8.data(), x8.size());
  ASSERT_TRUE(y.ok()) << y.message();
  ASSERT_EQ(y->size(), 8000u);
  double worst = 0;
  for (size_t i = 200; i < 7800; ++i) worst = std::max(worst, std::abs(static_cast<double>((*y)[i]) - x16[i]));
  EXPECT_LT(worst, 2e-3);  // the kernel's stopband ~−90 dB, its table ~1e-5; 3000 Hz is inside the pass band (the transition is 0.9 ± 0.1 of Nyquist)
}

TEST(RateDoubler, StreamEqualsOfflineAtAnyBlockSizeAndAfterReset) {
  const std::vector<float> x = tones(8000, 1234);
  auto offline = double_rate(x.data(), x.size());
  ASSERT_TRUE(offline.ok());
  auto doubler = RateDoubler::Create();
  ASSERT_TRUE(doubler.ok());
  for (size_t block : {1u, 7u, 128u, 5000u}) {
    std::vector<float> out;
    for (size_t i = 0; i < x.size(); i += block) doubler->push(x.data() + i, std::min(block, x.size() - i), out);
    EXPECT_EQ(out.size(), 2 * (x.size() - doubler->delay_input_samples())) << "block " << block;
    doubler->finish(out);  // and a new signal starts
    EXPECT_EQ(out, *offline) << "block " << block;
  }
}

TEST(RateDoubler, SignalsShorterThanTheDelayAndTheEvenSamples) {
  const float one[] = {1.f};
  auto y = double_rate(one, 1);
  ASSERT_TRUE(y.ok());
  ASSERT_EQ(y->size(), 2u);
  EXPECT_NEAR((*y)[0], 0.9, 1e-3);  // f·h(0) = f: an impulse is low-passed to the cutoff
  // Full band (cutoff 1): the even samples are the input exactly (h(0) = 1, h(integer) = 0).
  RateDoublerOptions full;
  full.cutoff = 1.0;
  const std::vector<float> x = tones(8000, 300);
  auto z = double_rate(x.data(), x.size(), full);
  ASSERT_TRUE(z.ok());
  for (size_t i = 0; i < x.size(); ++i) ASSERT_FLOAT_EQ((*z)[2 * i], x[i]) << i;
}

TEST(RateDoubler, RefusesBadOptions) {
  RateDoublerOptions o;
  o.cutoff = 0;
  EXPECT_EQ(RateDoubler::Create(o).message(), "rate doubler: cutoff 0.000000, expected (0, 1]");
  o = {};
  o.zero_crossings = 0;
  EXPECT_EQ(RateDoubler::Create(o).message(), "rate doubler: zero crossings 0, expected 1..256");
}

}  // namespace
}  // namespace avhmm
