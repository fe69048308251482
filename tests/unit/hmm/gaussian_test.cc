// Component densities against the textbook formula (explicit inverse and determinant, a
// different computation), state mixtures, and validate()'s messages.
#include "avhmm/hmm/gaussian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

namespace avhmm {
namespace {

GmmHmm random_model(int N, int M, int D, CovarianceType type, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.1, 1.0);
  GmmHmm m;
  m.covariance_type = type;
  m.initial = Eigen::VectorXd::Constant(N, 1.0 / N);
  m.transition = Eigen::MatrixXd::Constant(N, N, 1.0 / N);
  m.weights.resize(N, M);
  for (int j = 0; j < N; ++j) {
    for (int k = 0; k < M; ++k) m.weights(j, k) = u(rng);
    m.weights.row(j) /= m.weights.row(j).sum();
  }
  m.means.resize(N * M, D);
  for (int k = 0; k < N * M; ++k)
    for (int d = 0; d < D; ++d) m.means(k, d) = g(rng);
  for (int k = 0; k < N * M; ++k) {
    Eigen::MatrixXd a(D, D);
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) a(r, c) = g(rng);
    Eigen::MatrixXd s = a * a.transpose() / D + 0.5 * Eigen::MatrixXd::Identity(D, D);
    if (type == CovarianceType::kDiagonal) s = Eigen::MatrixXd(s.diagonal().asDiagonal());
    m.covariances.push_back(s);
  }
  return m;
}

class GaussianTyped : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(GaussianTyped, DensitiesMatchTheTextbookFormula) {
  const GmmHmm model = random_model(3, 2, 5, GetParam(), 1);
  std::mt19937 rng(2);
  std::normal_distribution<double> g;
  Eigen::MatrixXd X(7, 5);
  for (int t = 0; t < 7; ++t)
    for (int d = 0; d < 5; ++d) X(t, d) = g(rng);
  auto cache = make_gaussian_cache(model);
  ASSERT_TRUE(cache.ok()) << cache.message();
  const Eigen::MatrixXd got = component_log_densities(*cache, X);
  ASSERT_EQ(got.rows(), 7);
  ASSERT_EQ(got.cols(), 6);
  for (int k = 0; k < 6; ++k) {
    const Eigen::MatrixXd inv = model.covariances[k].inverse();
    const double det = model.covariances[k].determinant();
    for (int t = 0; t < 7; ++t) {
      const Eigen::VectorXd d = X.row(t).transpose() - model.means.row(k).transpose();
      const double expected = -0.5 * (5 * std::log(2 * M_PI) + std::log(det) + d.dot(inv * d));
      EXPECT_NEAR(got(t, k), expected, 1e-11) << "t=" << t << " k=" << k;
    }
  }
  const Eigen::MatrixXd states = state_log_likelihoods(model, got);
  for (int t = 0; t < 7; ++t)
    for (int j = 0; j < 3; ++j) {
      double p = 0;
      for (int m = 0; m < 2; ++m) p += model.weights(j, m) * std::exp(got(t, j * 2 + m));
      EXPECT_NEAR(states(t, j), std::log(p), 1e-12);
    }
}

INSTANTIATE_TEST_SUITE_P(FullAndDiagonal, GaussianTyped,
                         ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) {
                           return info.param == CovarianceType::kFull ? "Full" : "Diagonal";
                         });

TEST(Gaussian, NonPositiveDefiniteCovarianceIsReported) {
  GmmHmm model = random_model(2, 2, 3, CovarianceType::kFull, 3);
  model.covariances[3](0, 0) = -1.0;
  auto cache = make_gaussian_cache(model);
  ASSERT_FALSE(cache.ok());
  EXPECT_NE(cache.message().find("state 1 mixture 1"), std::string::npos) << cache.message();
  EXPECT_NE(cache.message().find("not positive definite"), std::string::npos) << cache.message();
}

TEST(Validate, NamesTheBadField) {
  const GmmHmm good = random_model(3, 2, 4, CovarianceType::kDiagonal, 4);
  EXPECT_TRUE(validate(good).ok()) << validate(good).message();

  GmmHmm m = good;
  m.transition.row(2) *= 0.93;
  EXPECT_EQ(validate(m).message(), "transition row 2 sums to 0.930000, expected 1");
  m = good;
  m.initial[0] = std::nan("");
  EXPECT_NE(validate(m).message().find("initial entry 0"), std::string::npos) << validate(m).message();
  m = good;
  m.weights(1, 0) += 0.5;
  EXPECT_NE(validate(m).message().find("weights row 1"), std::string::npos) << validate(m).message();
  m = good;
  m.covariances[4](0, 1) = 0.1;
  m.covariances[4](1, 0) = 0.1;
  EXPECT_NE(validate(m).message().find("off-diagonal"), std::string::npos) << validate(m).message();
  m = good;
  m.means.conservativeResize(5, 4);
  EXPECT_NE(validate(m).message().find("means is 5x4, expected 6x4"), std::string::npos) << validate(m).message();
  m = good;
  m.means(2, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(validate(m).message().find("means row 2 column 3"), std::string::npos) << validate(m).message();

  GmmHmm full = random_model(2, 1, 3, CovarianceType::kFull, 5);
  EXPECT_TRUE(validate(full).ok());
  full.covariances[1] = -full.covariances[1];
  EXPECT_NE(validate(full).message().find("state 1 mixture 0 (component 1) is not positive definite"),
            std::string::npos) << validate(full).message();
  full = random_model(2, 1, 3, CovarianceType::kFull, 5);
  full.covariances[0](0, 2) += 0.3;
  EXPECT_NE(validate(full).message().find("not symmetric"), std::string::npos) << validate(full).message();
}

}  // namespace
}  // namespace avhmm
