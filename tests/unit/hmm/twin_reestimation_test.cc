// reestimate_with_twins against closed forms: twins equal to their clean sequences change
// nothing against one plain EM step on the clean data; twins shifted by d move every mean
// by w·d / (1 + w) and leave transitions and mixture weights as the clean E-step gives
// them; a twin weight of 0 is the clean EM step; bad pairings are refused by name.
#include <gtest/gtest.h>

#include <limits>

#include "avhmm/common/random.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/hmm/initialize.h"
#include "avhmm/hmm/twin_reestimation.h"
#include "hmm_test_data.h"

namespace avhmm {
namespace {

using test::synthetic_sequences;

// Exact EM with the pruning-free, log-domain E-step the twin re-estimation itself runs.
BaumWelchOptions exact_options() {
  BaumWelchOptions o = test::exact_em_options(1);
  o.min_posterior = 0;
  o.density_beam = std::numeric_limits<double>::infinity();
  o.forward_backward = ForwardBackwardKind::kLog;
  o.kernel = ProjectionKernel::kPortable;
  return o;
}

void expect_near(const GmmHmm& a, const GmmHmm& b, double tolerance) {
  EXPECT_LT((a.initial - b.initial).cwiseAbs().maxCoeff(), tolerance);
  EXPECT_LT((a.transition - b.transition).cwiseAbs().maxCoeff(), tolerance);
  EXPECT_LT((a.weights - b.weights).cwiseAbs().maxCoeff(), tolerance);
  EXPECT_LT((a.means - b.means).cwiseAbs().maxCoeff(), tolerance);
  for (size_t k = 0; k < a.covariances.size(); ++k)
    EXPECT_LT((a.covariances[k] - b.covariances[k]).cwiseAbs().maxCoeff(), tolerance) << k;
}

class TwinReestimation : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(TwinReestimation, IdenticalTwinsAreOneCleanEmStep) {
  const auto clean = synthetic_sequences(6, 60, 3, 4);
  auto start = initialize_model(clean, 3, 2, GetParam(), 5);
  ASSERT_TRUE(start.ok()) << start.message();
  GmmHmm plain = *start, twinned = *start, unweighted = *start;
  ASSERT_TRUE(baum_welch(clean, exact_options(), &plain).ok());
  std::vector<Eigen::MatrixXd> all = clean;
  std::vector<int> twin_of(6, -1);
  for (int s = 0; s < 6; ++s) all.push_back(clean[static_cast<size_t>(s)]), twin_of.push_back(s);
  auto report = reestimate_with_twins(all, twin_of, 1.0, exact_options(), &twinned);
  ASSERT_TRUE(report.ok()) << report.message();
  EXPECT_EQ(report->clean_sequences, 6);
  EXPECT_EQ(report->twin_sequences, 6);
  expect_near(plain, twinned, 1e-8);
  // Weight 0: the twins count for nothing.
  std::vector<Eigen::MatrixXd> shifted = all;
  for (size_t s = 6; s < 12; ++s) shifted[s].array() += 5.0;
  ASSERT_TRUE(reestimate_with_twins(shifted, twin_of, 0.0, exact_options(), &unweighted).ok());
  expect_near(plain, unweighted, 1e-8);
}

TEST_P(TwinReestimation, ShiftedTwinsMoveTheMeansByTheirShareOfTheShift) {
  const auto clean = synthetic_sequences(5, 50, 3, 8);
  auto start = initialize_model(clean, 3, 2, GetParam(), 2);
  ASSERT_TRUE(start.ok());
  GmmHmm plain = *start, twinned = *start;
  ASSERT_TRUE(baum_welch(clean, exact_options(), &plain).ok());
  const Eigen::RowVector3d d(1.5, -2.0, 0.0);
  std::vector<Eigen::MatrixXd> all = clean;
  std::vector<int> twin_of(5, -1);
  for (int s = 0; s < 5; ++s) {
    all.push_back(clean[static_cast<size_t>(s)].rowwise() + d);
    twin_of.push_back(s);
  }
  const double w = 0.5;
  ASSERT_TRUE(reestimate_with_twins(all, twin_of, w, exact_options(), &twinned).ok());
  for (int k = 0; k < plain.num_components(); ++k) {
    const Eigen::RowVector3d expected = plain.means.row(k) + w / (1 + w) * d;
    EXPECT_LT((twinned.means.row(k) - expected).cwiseAbs().maxCoeff(), 1e-8) << k;
  }
  // The posteriors are the clean ones: transitions and weights as the clean EM step's.
  EXPECT_LT((twinned.transition - plain.transition).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((twinned.weights - plain.weights).cwiseAbs().maxCoeff(), 1e-10);
  // A shift widens the covariance along it: Σ' = Σ + w/(1+w)² d dᵀ (a two-point mixture).
  if (GetParam() == CovarianceType::kFull) {
    const Eigen::Matrix3d spread = w / ((1 + w) * (1 + w)) * d.transpose() * d;
    EXPECT_LT((twinned.covariances[0] - plain.covariances[0] - spread).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST_P(TwinReestimation, RefusesBadPairings) {
  const auto clean = synthetic_sequences(3, 40, 3, 1);
  auto model = initialize_model(clean, 2, 1, GetParam(), 1);
  ASSERT_TRUE(model.ok());
  std::vector<Eigen::MatrixXd> all = clean;
  all.push_back(clean[0].topRows(30));
  auto shorter = reestimate_with_twins(all, {-1, -1, -1, 0}, 1.0, exact_options(), &*model);
  ASSERT_FALSE(shorter.ok());
  EXPECT_NE(shorter.message().find("frames"), std::string::npos) << shorter.message();
  all.back() = clean[0];
  EXPECT_FALSE(reestimate_with_twins(all, {-1, -1, 3, 0}, 1.0, exact_options(), &*model).ok());  // a twin of a twin
  EXPECT_FALSE(reestimate_with_twins(all, {-1, -1, -1}, 1.0, exact_options(), &*model).ok());
  EXPECT_FALSE(reestimate_with_twins(all, {0, 0, 0, 0}, 1.0, exact_options(), &*model).ok());
  EXPECT_FALSE(reestimate_with_twins(all, {-1, -1, -1, 0}, -1.0, exact_options(), &*model).ok());
}

INSTANTIATE_TEST_SUITE_P(Covariances, TwinReestimation,
                         ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) { return info.param == CovarianceType::kFull ? "Full" : "Diagonal"; });

}  // namespace
}  // namespace avhmm
