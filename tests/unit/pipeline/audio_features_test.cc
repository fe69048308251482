#include "avhmm/pipeline/audio_features.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <optional>
#include <string>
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

// The live contract: a stream gives batch's numbers bit for bit at any block size, with the
// plain, the adaptive (a running recursion over the whole signal) and a projected front end.
TEST(AudioObservations, StreamingEqualsOfflineAtAnyBlockSize) {
  const double rate = 16000;
  const std::vector<float> x = chirp(rate, 1.3);
  auto mfcc = mfcc_at_rate(x.data(), x.size(), rate, MfccOptions{});
  ASSERT_TRUE(mfcc.ok()) << mfcc.message();
  FeatureProjection projection;
  projection.mean = Eigen::VectorXd::LinSpaced(77, -1, 1);
  projection.matrix = Eigen::MatrixXd::Random(9, 77);
  // A mapping that moves frames near the mean by +0.3 in cepstrum 2 (frontend/feature_mapping.h).
  FeatureMapping mapping;
  mapping.weights = Eigen::Vector2d(0.5, 0.5);
  mapping.means = Eigen::MatrixXd::Zero(2, 11);
  mapping.means.row(1).setConstant(2.0);
  mapping.variances = Eigen::MatrixXd::Ones(2, 11);
  mapping.offsets = Eigen::MatrixXd::Zero(2, 11);
  mapping.offsets(0, 2) = 0.3;
  for (const char* kind : {"plain", "adaptive", "adaptive + projection", "adaptive + mapping"}) {
    FeatureNormalization norm = some_normalization(11);
    const bool adaptive = std::string(kind) != "plain", projected = std::string(kind) == "adaptive + projection";
    if (adaptive) {
      norm.adapt_prior_frames = 10;
      norm.adapt_time_constant_frames = 20;
      norm.adapt_variance = true;
    }
    // 7 stacked frames each: ±3, or 5 past and 1 future (the live model's shape).
    const ContextWindow context = std::string(kind) == "adaptive" ? ContextWindow{5, 1} : ContextWindow{3, 3};
    const bool mapped = std::string(kind) == "adaptive + mapping";
    auto offline = audio_observations(*mfcc, &norm, context, projected ? &projection : nullptr,
                                      mapped ? &mapping : nullptr);
    ASSERT_TRUE(offline.ok()) << offline.message();
    ASSERT_EQ(offline->cols(), projected ? 9 : 77);
    if (mapped) {  // the mapping is applied: cepstrum 2 of the frames near the mean moved
      auto unmapped = audio_observations(*mfcc, &norm, context);
      ASSERT_TRUE(unmapped.ok());
      EXPECT_GT((*offline - *unmapped).cwiseAbs().maxCoeff(), 0.1);
    }
    for (size_t block : {1u, 160u, 367u, 4096u}) {
      auto stream = AudioObservationStream::Create(MfccOptions{}, rate, norm, context,
                                                   projected ? std::optional<FeatureProjection>(projection) : std::nullopt,
                                                   mapped ? std::optional<FeatureMapping>(mapping) : std::nullopt);
      ASSERT_TRUE(stream.ok()) << stream.message();
      ASSERT_EQ(stream->dim(), offline->cols());
      Eigen::MatrixXd streamed(offline->rows(), offline->cols());
      Eigen::VectorXd frame(stream->dim());
      int t = 0;
      for (int pass = 0; pass < 2; ++pass) {  // reset() starts a new signal: the same frames again
        t = 0;
        stream->reset();
        for (size_t i = 0; i < x.size(); i += block) {
          const Status pushed = stream->push(x.data() + i, std::min(block, x.size() - i));
          ASSERT_TRUE(pushed.ok()) << pushed.message();
          while (stream->pop(frame)) streamed.row(t++) = frame.transpose();
        }
        ASSERT_TRUE(stream->finish().ok());
        while (stream->pop(frame)) streamed.row(t++) = frame.transpose();
        ASSERT_EQ(t, offline->rows()) << kind << ", block " << block;
        EXPECT_EQ(streamed, *offline) << kind << ", block " << block << ", pass " << pass;
      }
    }
  }
}

TEST(AudioObservations, AdaptiveNormalisationFollowsAChannelGain) {
  // A channel (a louder microphone) adds a constant to the cepstra; after a few time
  // constants the adaptive front end gives nearly what it gives without it, the plain one not.
  Eigen::MatrixXd mfcc = Eigen::MatrixXd::Random(400, 11);
  Eigen::MatrixXd shifted = mfcc.rowwise() + Eigen::RowVectorXd::LinSpaced(11, 2, 5);
  FeatureNormalization norm = some_normalization(11);
  norm.adapt_prior_frames = 25;
  norm.adapt_time_constant_frames = 50;
  auto a = audio_observations(mfcc, &norm, {0, 0}), b = audio_observations(shifted, &norm, {0, 0});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((a->bottomRows(100) - b->bottomRows(100)).cwiseAbs().maxCoeff(), 0.05);
  norm.adapt_time_constant_frames = 0;
  auto c = audio_observations(mfcc, &norm, {0, 0}), d = audio_observations(shifted, &norm, {0, 0});
  EXPECT_GT((c->bottomRows(100) - d->bottomRows(100)).cwiseAbs().minCoeff(), 0.4);
}

TEST(FeatureProjection, PcaKeepsTheDirectionsOfLargestVariance) {
  // Data spread 10 : 3 : 0.1 along three known orthonormal directions in 5-D.
  std::mt19937 engine(7);
  std::normal_distribution<double> normal(0, 1);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Random(5, 5).householderQr().householderQ();
  Eigen::MatrixXd x(2000, 5);
  for (int t = 0; t < x.rows(); ++t) {
    const Eigen::VectorXd f = 10 * normal(engine) * basis.col(0) + 3 * normal(engine) * basis.col(1) +
                              0.1 * normal(engine) * basis.col(2) + Eigen::VectorXd::Constant(5, 4.0);
    x.row(t) = f.transpose();
  }
  auto p = estimate_pca_projection({x.topRows(700), x.bottomRows(1300)}, 2);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_LT((p->mean - Eigen::VectorXd::Constant(5, 4.0)).cwiseAbs().maxCoeff(), 0.8);
  EXPECT_NEAR(std::abs(p->matrix.row(0).dot(basis.col(0))), 1.0, 1e-3);
  EXPECT_NEAR(std::abs(p->matrix.row(1).dot(basis.col(1))), 1.0, 1e-2);
  EXPECT_LT((p->matrix * p->matrix.transpose() - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  auto y = apply_projection(*p, x);
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->cols(), 2);
  EXPECT_NEAR(std::sqrt(y->col(0).squaredNorm() / x.rows()), 10.0, 0.6);
  EXPECT_NE(estimate_pca_projection({x}, 6).message().find("expected 1 .. 5"), std::string::npos);
  EXPECT_NE(estimate_pca_projection({}, 2).message().find("fewer than 2 frames"), std::string::npos);
  EXPECT_NE(apply_projection(*p, Eigen::MatrixXd::Zero(3, 4)).message().find("expected 5"), std::string::npos);
}

TEST(AudioObservations, NormalisesBeforeStacking) {
  Eigen::MatrixXd mfcc = Eigen::MatrixXd::Random(12, 11);
  const FeatureNormalization norm = some_normalization(11);
  auto stacked = audio_observations(mfcc, &norm, ContextWindow{2, 2});
  ASSERT_TRUE(stacked.ok());
  // Centre column block (k = tc) of row t is frame t, normalised.
  for (int t = 0; t < 12; ++t) {
    const Eigen::VectorXd expected = (mfcc.row(t).transpose() - norm.mean).cwiseQuotient(norm.stddev);
    EXPECT_LT((stacked->row(t).segment(2 * 11, 11).transpose() - expected).norm(), 1e-14);
  }
  const FeatureNormalization wrong = some_normalization(5);
  EXPECT_FALSE(audio_observations(mfcc, &wrong, ContextWindow{2, 2}).ok());
}

}  // namespace
}  // namespace avhmm
