#include "avhmm/pipeline/audio_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace avhmm {
namespace {

std::vector<float> chirp(double rate, double seconds) {
  std::vector<float> x(static_cast<size_t>(rate * seconds));
  std::mt19937 engine(3);
  std::normal_distribution<float> noise(0.f, 0.01f);
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = i / rate;
    x[i] = static_cast<float>(0.3 * std::sin(2 * M_PI * (200 + 900 * t) * t)) + noise(engine);
  }
  return x;
}

FeatureNormalization some_normalization(int dim) {
  FeatureNormalization n;
  n.mean = Eigen::VectorXd::LinSpaced(dim, -3, 3);
  n.stddev = Eigen::VectorXd::LinSpaced(dim, 1, 4);
  return n;
}

TEST(AudioObservations, StreamingEqualsOfflineAtAnyBlockSize) {
  const double rate = 16000;
  const std::vector<float> x = chirp(rate, 1.3);
  const FeatureNormalization norm = some_normalization(11);
  auto mfcc = mfcc_at_rate(x.data(), x.size(), rate, MfccOptions{});
  ASSERT_TRUE(mfcc.ok()) << mfcc.message();
  auto offline = audio_observations(*mfcc, &norm, 3);
  ASSERT_TRUE(offline.ok()) << offline.message();
  for (size_t block : {1u, 160u, 367u, 4096u}) {
    auto stream = AudioObservationStream::Create(MfccOptions{}, rate, norm, 3);
    ASSERT_TRUE(stream.ok()) << stream.message();
    Eigen::MatrixXd streamed(offline->rows(), offline->cols());
    Eigen::VectorXd frame(stream->dim());
    int t = 0;
    for (size_t i = 0; i < x.size(); i += block) {
      const Status pushed = stream->push(x.data() + i, std::min(block, x.size() - i));
      ASSERT_TRUE(pushed.ok()) << pushed.message();
      while (stream->pop(frame)) streamed.row(t++) = frame.transpose();
    }
    ASSERT_TRUE(stream->finish().ok());
    while (stream->pop(frame)) streamed.row(t++) = frame.transpose();
    ASSERT_EQ(t, offline->rows()) << "block " << block;
    EXPECT_EQ(streamed, *offline) << "block " << block;
  }
}

TEST(AudioObservations, NormalisesBeforeStacking) {
  Eigen::MatrixXd mfcc = Eigen::MatrixXd::Random(12, 11);
  const FeatureNormalization norm = some_normalization(11);
  auto stacked = audio_observations(mfcc, &norm, 2);
  ASSERT_TRUE(stacked.ok());
  // Centre column block (k = tc) of row t is frame t, normalised.
  for (int t = 0; t < 12; ++t) {
    const Eigen::VectorXd expected = (mfcc.row(t).transpose() - norm.mean).cwiseQuotient(norm.stddev);
    EXPECT_LT((stacked->row(t).segment(2 * 11, 11).transpose() - expected).norm(), 1e-14);
  }
  const FeatureNormalization wrong = some_normalization(5);
  EXPECT_FALSE(audio_observations(mfcc, &wrong, 2).ok());
}

}  // namespace
}  // namespace avhmm
