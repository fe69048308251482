// PCA and FastICA properties: PCA with every component is lossless; FastICA recovers known
// non-Gaussian sources (unmixing × true mixing ≈ a signed permutation); deterministic per seed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "avhmm/common/random.h"
#include "avhmm/visual/fast_ica.h"
#include "avhmm/visual/pca.h"

namespace avhmm {
namespace {

// T frames of 3 independent unit-variance non-Gaussian sources: uniform (sub-Gaussian),
// Laplacian (super-Gaussian) and a sine (bimodal).
Eigen::MatrixXd make_sources(int frames, std::uint64_t seed) {
  Random random(seed);
  Eigen::MatrixXd s(frames, 3);
  for (int t = 0; t < frames; ++t) {
    s(t, 0) = random.uniform(-1, 1);
    const double u = random.uniform(-0.5, 0.5);
    s(t, 1) = (u < 0 ? 1 : -1) * std::log(1 - 2 * std::abs(u));
    s(t, 2) = std::sin(0.05 * t + 0.3);
  }
  s = s.rowwise() - s.colwise().mean();
  const Eigen::RowVectorXd sd = (s.array().square().colwise().mean()).sqrt();
  return s.array().rowwise() / sd.array();
}

TEST(Pca, AllComponentsReconstructTheData) {
  Random random(3);
  Eigen::MatrixXd data(50, 6);
  for (Eigen::Index i = 0; i < data.size(); ++i) data(i) = random.normal();
  data.col(3) = 2 * data.col(0) - data.col(1) + 0.5 * data.col(3);
  PcaOptions options;
  options.num_components = 6;
  auto pca = fit_pca(data, options);
  ASSERT_TRUE(pca.ok()) << pca.message();
  const Eigen::MatrixXd back = pca_inverse_transform(*pca, pca_transform(*pca, data));
  EXPECT_LT((back - data).cwiseAbs().maxCoeff(), 1e-10);
  // Orthonormal rows, decreasing variance, and the variances sum to the trace.
  EXPECT_LT((pca->components * pca->components.transpose() - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-10);
  for (int k = 1; k < 6; ++k) EXPECT_GE(pca->explained_variance(k - 1), pca->explained_variance(k));
  EXPECT_NEAR(pca->explained_variance.sum(), pca->total_variance, 1e-9 * pca->total_variance);
}

TEST(Pca, VarianceFractionPicksTheSmallestK) {
  Eigen::MatrixXd data = Eigen::MatrixXd::Zero(40, 3);
  Random random(5);
  for (int t = 0; t < 40; ++t) {
    data(t, 0) = 10 * random.normal();  // variance ~100
    data(t, 1) = 1 * random.normal();   // ~1
    data(t, 2) = 0.1 * random.normal();
  }
  PcaOptions options;
  options.variance_fraction = 0.9;
  auto pca = fit_pca(data, options);
  ASSERT_TRUE(pca.ok()) << pca.message();
  EXPECT_EQ(pca->num_components(), 1);
}

TEST(Pca, RejectsBadInput) {
  Eigen::MatrixXd one_row = Eigen::MatrixXd::Ones(1, 3);
  EXPECT_FALSE(fit_pca(one_row).ok());
  Eigen::MatrixXd with_nan = Eigen::MatrixXd::Ones(5, 3);
  with_nan(2, 1) = std::nan("");
  auto r = fit_pca(with_nan);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("NaN"), std::string::npos);
  PcaOptions options;
  options.num_components = 3;
  Eigen::MatrixXd rank_one(10, 3);
  for (int t = 0; t < 10; ++t) rank_one.row(t) << t, 2 * t, -t;
  EXPECT_FALSE(fit_pca(rank_one, options).ok());
}

TEST(FastIca, UnmixingTimesMixingIsASignedPermutation) {
  const Eigen::MatrixXd sources = make_sources(4000, 7);
  Eigen::MatrixXd mixing(3, 3);
  mixing << 1.0, 0.6, -0.3, 0.2, 1.0, 0.5, -0.4, 0.3, 1.0;
  const Eigen::MatrixXd data = (sources * mixing.transpose()).rowwise() + Eigen::RowVector3d(5, -2, 1);
  auto ica = fit_fast_ica(data);
  ASSERT_TRUE(ica.ok()) << ica.message();
  EXPECT_TRUE(ica->converged);
  EXPECT_LT(ica->iterations, 200);
  const Eigen::MatrixXd p = ica->unmixing * mixing;
  for (int i = 0; i < 3; ++i) {
    Eigen::Index j;
    const double top = p.row(i).cwiseAbs().maxCoeff(&j);
    EXPECT_NEAR(top, 1.0, 0.03) << p;
    for (int c = 0; c < 3; ++c)
      if (c != j) EXPECT_LT(std::abs(p(i, c)), 0.05) << p;
  }
  // mixing is the pseudo-inverse of unmixing; sources have unit variance.
  EXPECT_LT((ica->unmixing * ica->mixing - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-10);
  const Eigen::MatrixXd s = fast_ica_transform(*ica, data);
  const Eigen::MatrixXd cov = s.transpose() * s / static_cast<double>(s.rows());
  EXPECT_LT((cov - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-8);
}

TEST(FastIca, SameSeedSameResultAndConvergenceIsReported) {
  const Eigen::MatrixXd data = make_sources(1000, 11) * Eigen::Matrix3d::Random().transpose();
  FastIcaOptions options;
  options.seed = 42;
  auto a = fit_fast_ica(data, options), b = fit_fast_ica(data, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->unmixing, b->unmixing);
  EXPECT_EQ(a->iterations, b->iterations);
  options.max_iterations = 1;
  options.tolerance = 1e-15;
  auto capped = fit_fast_ica(data, options);
  ASSERT_TRUE(capped.ok());
  EXPECT_FALSE(capped->converged);
  EXPECT_EQ(capped->iterations, 1);
  EXPECT_GT(capped->final_change, 1e-15);
}

TEST(FastIca, RejectsSingularData) {
  Eigen::MatrixXd data(100, 2);
  for (int t = 0; t < 100; ++t) data.row(t) << t % 7, 2 * (t % 7);
  auto r = fit_fast_ica(data);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("singular"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace avhmm
