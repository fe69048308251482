// Parallel features and the mapping fitted on them: the pairs line up (same frames, clean
// twins as themselves), and a mapping fitted on telephone-band copies brings another
// utterance's telephone-band frames closer to its clean frames than they were (independent
// of how the mapping works inside: distances between front-end outputs).
#include "avhmm/augment/parallel_features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "avhmm/common/random.h"
#include "avhmm/frontend/feature_mapping.h"
#include "avhmm/pipeline/audio_features.h"

namespace avhmm {
namespace {

// A voice-like signal: harmonics of a wandering pitch under a moving formant, with pauses and
// a little noise, different for each seed.
std::vector<float> voice(std::uint64_t seed, double rate = 16000, double seconds = 2.0) {
  Random random(seed);
  std::vector<float> x(static_cast<size_t>(rate * seconds));
  double phase = 0;
  const double f0 = 100 + 60 * random.uniform(), formant_rate = 1 + 2 * random.uniform();
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = i / rate, pitch = f0 * (1 + 0.1 * std::sin(2 * M_PI * 0.7 * t));
    phase += 2 * M_PI * pitch / rate;
    const double formant = 600 + 1500 * (0.5 + 0.5 * std::sin(2 * M_PI * formant_rate * t)), gate = std::sin(2 * M_PI * 1.3 * t) > -0.3;
    double v = 0;
    for (int h = 1; h * pitch < 7000; ++h) v += std::sin(h * phase) / (1 + std::pow((h * pitch - formant) / 400, 2));
    x[i] = static_cast<float>(gate * 0.05 * v + 0.002 * random.normal());
  }
  return x;
}

MfccOptions front_end() {
  MfccOptions o;
  o.frame_rate_hz = 25;
  o.include_c0 = true;
  o.high_freq_hz = 5512.5;
  o.num_mel_bins = 26;
  return o;
}

TEST(ParallelFeatures, PairsLineUpWithTheCleanTwins) {
  const std::vector<std::vector<float>> speech = {voice(1), voice(2, 16000, 1.3)};
  ParallelFeatureOptions options;
  ASSERT_TRUE(parse_condition_ranges("phone,pink:5..20").ok());
  options.conditions = *parse_condition_ranges("phone,pink:5..20");
  options.resampled_hz = {8000};
  auto pairs = parallel_features(speech, 16000, front_end(), nullptr, options);
  ASSERT_TRUE(pairs.ok()) << pairs.message();
  ASSERT_EQ(pairs->noisy.size(), 2u * 4);  // phone, pink, 8 kHz, clean per utterance
  for (size_t i = 0; i < pairs->noisy.size(); ++i) {
    EXPECT_EQ(pairs->noisy[i].rows(), pairs->clean[i].rows()) << i;
    EXPECT_EQ(pairs->noisy[i].cols(), 12) << i;
  }
  EXPECT_EQ(pairs->clean[0], pairs->clean[1]);  // the same clean twin for every copy of utterance 0
  EXPECT_EQ(pairs->noisy[3], pairs->clean[3]);  // the clean frames as their own twins
  EXPECT_GT((pairs->noisy[0] - pairs->clean[0]).cwiseAbs().maxCoeff(), 0.5);  // the phone band changed them
  EXPECT_EQ(pairs->clean[0].rows(), 50);  // 2 s at 25 frames a second
  EXPECT_LE(std::abs(pairs->noisy[2].rows() - 50), 2);

  options.conditions = *parse_condition_ranges("babble:10");
  EXPECT_EQ(parallel_features(speech, 16000, front_end(), nullptr, options).message(),
            "parallel features: babble needs a voice bank");
  options.conditions.clear();
  options.resampled_hz = {3000};
  EXPECT_NE(parallel_features(speech, 16000, front_end(), nullptr, options).message().find("resampled rate 3000"),
            std::string::npos);
}

TEST(ParallelFeatures, AMappingFittedOnTelephoneCopiesBringsAnUnseenVoiceCloserToClean) {
  std::vector<std::vector<float>> speech;
  for (std::uint64_t s = 1; s <= 12; ++s) speech.push_back(voice(s));
  ParallelFeatureOptions options;
  options.conditions = *parse_condition_ranges("phone");
  auto pairs = parallel_features(speech, 16000, front_end(), nullptr, options);
  ASSERT_TRUE(pairs.ok()) << pairs.message();
  FeatureMappingOptions fit;
  fit.components = 8;
  auto mapping = fit_feature_mapping(pairs->noisy, pairs->clean, fit);
  ASSERT_TRUE(mapping.ok()) << mapping.message();

  const std::vector<float> unseen = voice(99);
  auto held = parallel_features({unseen}, 16000, front_end(), nullptr, options);
  ASSERT_TRUE(held.ok());
  const Eigen::MatrixXd& phone = held->noisy[0];
  const Eigen::MatrixXd& clean = held->clean[0];
  Eigen::MatrixXd mapped = phone;
  ASSERT_TRUE(apply_feature_mapping(*mapping, mapped).ok());
  const double before = (phone - clean).squaredNorm(), after = (mapped - clean).squaredNorm();
  EXPECT_LT(after, 0.5 * before) << "before " << before << ", after " << after;
  // Clean frames stay nearly where they are.
  Eigen::MatrixXd clean_mapped = clean;
  ASSERT_TRUE(apply_feature_mapping(*mapping, clean_mapped).ok());
  EXPECT_LT((clean_mapped - clean).squaredNorm(), 0.25 * before);
}

}  // namespace
}  // namespace avhmm
