// Component densities against the textbook formula (explicit inverse and determinant, a
// different computation), state mixtures, and validate()'s messages.
#include "avhmm/hmm/gaussian.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "avhmm/common/log_math.h"
#include "avhmm/hmm/forward_backward.h"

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

// Frames drawn from the model's components, whose means are `spread` apart per dimension.
Eigen::MatrixXd frames_from(const GmmHmm& model, int T, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd X(T, model.dim());
  for (int t = 0; t < T; ++t) {
    const int k = (t / 7) % model.num_components();  // runs of 7 frames per component
    const Eigen::MatrixXd L = model.covariances[k].llt().matrixL();
    Eigen::VectorXd z(model.dim());
    for (auto& v : z) v = g(rng);
    X.row(t) = (model.means.row(k).transpose() + L * z).transpose();
  }
  return X;
}

// Pruning leaves every density it computes as component_log_densities has it (same
// kernel, same bits), and -Inf only where the weighted log-likelihood is more than the beam
// below the frame's best, with the dropped mass bounded per state; with that bound the
// scaled forward-backward certifies the result, and the state posteriors and log P(O | λ)
// agree with the unpruned ones to rounding.
// The shortcuts of state_log_likelihoods (no exp where the other mixtures are negligible,
// the count of tied best terms, -Inf) against the literal log Σ_m c_jm N_jm in long
// double, at frame counts that leave every remainder of a 4-frame register.
TEST(StateLogLikelihoods, ShortcutsEqualTheLiteralMixtureSum) {
  GmmHmm model;
  model.initial = Eigen::VectorXd::Constant(2, 0.5);
  model.weights.resize(2, 3);
  model.weights << 0.5, 0.3, 0.2, 0.0, 0.6, 0.4;  // state 1's first mixture has weight 0
  const double log_weight[2][3] = {{std::log(0.5), std::log(0.3), std::log(0.2)},
                                   {kLogZero, std::log(0.6), std::log(0.4)}};
  // Per frame, the three mixtures' terms c_jm + log N_jm relative to a base: far apart, tied,
  // close, impossible.
  const double patterns[][3] = {{0, -60, -800}, {-45, 0, -39}, {0, 0, -100},   {-3, 0, -1},
                                {kLogZero, kLogZero, kLogZero}, {-20, kLogZero, 0}, {0, -38.5, -41}};
  for (int T : {1, 3, 4, 5, 7, 8, 9}) {
    SCOPED_TRACE("T=" + std::to_string(T));
    Eigen::MatrixXd densities(T, 6);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < 2; ++j)
        for (int m = 0; m < 3; ++m) {
          const double term = -1234.5 + 7 * t + patterns[(t + 3 * j) % 7][m];
          densities(t, 3 * j + m) = m == 0 && j == 1 ? -50.0 : term - log_weight[j][m];
        }
    const Eigen::MatrixXd got = state_log_likelihoods(model, densities);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < 2; ++j) {
        long double mx = -INFINITY, sum = 0;
        for (int m = 0; m < 3; ++m) mx = std::max<long double>(mx, densities(t, 3 * j + m) + log_weight[j][m]);
        if (mx == -INFINITY) {
          EXPECT_EQ(got(t, j), kLogZero) << "t=" << t << " j=" << j;
          continue;
        }
        for (int m = 0; m < 3; ++m) sum += std::exp(static_cast<long double>(densities(t, 3 * j + m) + log_weight[j][m]) - mx);
        EXPECT_NEAR(got(t, j), static_cast<double>(mx + std::log(sum)), 1e-12) << "t=" << t << " j=" << j;
        if (sum < 1 + 1e-16L) EXPECT_EQ(got(t, j), static_cast<double>(mx)) << "t=" << t << " j=" << j;  // one best by far
      }
  }
}

TEST(PrunedDensities, PruneOnlyBeyondTheBeamBoundTheDroppedMassAndKeepPosteriors) {
  GmmHmm model = random_model(3, 2, 12, CovarianceType::kFull, 8);
  model.means *= 3.0;  // components hundreds of nats apart
  const Eigen::MatrixXd X = frames_from(model, 90, 9);
  const double beam = 100;
  for (ProjectionKernel kernel : supported_projection_kernels()) {
    SCOPED_TRACE(projection_kernel_name(kernel));
    auto cache = make_gaussian_cache(model, kernel);
    ASSERT_TRUE(cache.ok()) << cache.message();
    const Eigen::MatrixXd exact = component_log_densities(*cache, X);
    long pruned = -1;
    Eigen::MatrixXd dropped;
    const Eigen::MatrixXd got = pruned_component_log_densities(model, *cache, X, beam, &dropped, &pruned);
    EXPECT_GT(pruned, X.rows()) << "the data should let it prune";
    ASSERT_EQ(dropped.rows(), X.rows());
    ASSERT_EQ(dropped.cols(), 3);
    long minus_inf = 0;
    for (Eigen::Index t = 0; t < X.rows(); ++t) {
      Eigen::VectorXd l(6);
      for (int k = 0; k < 6; ++k) l[k] = exact(t, k) + std::log(model.weights(k / 2, k % 2));
      Eigen::Vector3d mass = Eigen::Vector3d::Zero();
      for (int k = 0; k < 6; ++k) {
        if (got(t, k) != kLogZero) {
          EXPECT_EQ(got(t, k), exact(t, k)) << "t=" << t << " k=" << k;
          continue;
        }
        ++minus_inf;
        mass[k / 2] += std::exp(l[k]);
        EXPECT_LT(l[k], l.maxCoeff() - beam) << "t=" << t << " k=" << k;
      }
      for (int j = 0; j < 3; ++j)
        if (mass[j] > 0) EXPECT_GE(dropped(t, j), std::log(mass[j])) << "t=" << t << " j=" << j;
        else EXPECT_EQ(dropped(t, j), kLogZero) << "t=" << t << " j=" << j;
    }
    EXPECT_EQ(minus_inf, pruned);
    const auto a = forward_backward_scaled(state_log_likelihoods(model, exact), model.initial, model.transition);
    const auto b =
        forward_backward_scaled_pruned(state_log_likelihoods(model, got), model.initial, model.transition, dropped);
    ASSERT_TRUE(a.ok()) << a.message();
    ASSERT_TRUE(b.ok()) << b.message();
    EXPECT_NEAR(b->log_likelihood, a->log_likelihood, 1e-12 * std::abs(a->log_likelihood));
    EXPECT_LT((b->state_posteriors - a->state_posteriors).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Nothing is pruned when every component is within the beam, or with an infinite beam.
TEST(PrunedDensities, NothingPrunedWithinTheBeam) {
  GmmHmm model = random_model(3, 2, 12, CovarianceType::kFull, 10);
  model.means *= 0.05;  // all components within a few nats of each other
  const Eigen::MatrixXd X = frames_from(model, 40, 11);
  auto cache = make_gaussian_cache(model);
  ASSERT_TRUE(cache.ok());
  const Eigen::MatrixXd exact = component_log_densities(*cache, X);
  long pruned = -1;
  Eigen::MatrixXd dropped;
  EXPECT_EQ(pruned_component_log_densities(model, *cache, X, 100, &dropped, &pruned), exact);
  EXPECT_EQ(pruned, 0);
  EXPECT_EQ(dropped.maxCoeff(), kLogZero);
  model.means *= 60.0;
  auto far = make_gaussian_cache(model);
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(pruned_component_log_densities(model, *far, X, std::numeric_limits<double>::infinity(), &dropped,
                                           &pruned),
            component_log_densities(*far, X));
  EXPECT_EQ(pruned, 0);
}

// Where the transitions force the path through the state the emissions make unlikely, a
// beam on the emissions would be wrong: the certificate refuses it.
TEST(PrunedDensities, TheCertificateRefusesPruningTheTransitionsContradict) {
  GmmHmm model = random_model(2, 2, 12, CovarianceType::kFull, 12);
  model.means *= 8.0;
  model.initial << 1, 0;
  model.transition << 1 - 1e-200, 1e-200, 1e-200, 1 - 1e-200;
  GmmHmm source = model;  // frames from state 1's components only
  source.means.topRows(2) = model.means.bottomRows(2);
  source.covariances[0] = model.covariances[2];
  source.covariances[1] = model.covariances[3];
  const Eigen::MatrixXd X = frames_from(source, 40, 13);
  auto cache = make_gaussian_cache(model);
  ASSERT_TRUE(cache.ok());
  long pruned = 0;
  Eigen::MatrixXd dropped;
  const Eigen::MatrixXd got = pruned_component_log_densities(model, *cache, X, 100, &dropped, &pruned);
  ASSERT_GT(pruned, 0);
  EXPECT_FALSE(forward_backward_scaled_pruned(state_log_likelihoods(model, got), model.initial, model.transition, dropped).ok());
}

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
