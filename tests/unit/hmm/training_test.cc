// Properties of Baum-Welch, typed over full and diagonal covariances: the log-likelihood
// never drops (EM's guarantee when no floor binds), log and scaled forward-backward give the
// same training, a uniform transition matrix is a GMM, degenerate data train without NaN
// and say what was floored, dead mixtures are counted, and results do not depend on the
// order in which parallel tasks run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "avhmm/common/random.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/hmm/forward_backward.h"
#include "avhmm/hmm/gaussian.h"
#include "avhmm/hmm/initialize.h"
#include "avhmm/hmm/viterbi.h"
#include "hmm_test_data.h"

namespace avhmm {
namespace {

using test::synthetic_sequences;

using test::exact_em_options;

bool all_finite(const GmmHmm& m) {
  bool ok = m.initial.allFinite() && m.transition.allFinite() && m.weights.allFinite() && m.means.allFinite();
  for (const auto& c : m.covariances) ok = ok && c.allFinite();
  return ok;
}

class Training : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(Training, LogLikelihoodNeverDecreases) {
  const auto data = synthetic_sequences(5, 120, 4, 1);
  auto model = initialize_model(data, 3, 2, GetParam(), 7);
  ASSERT_TRUE(model.ok()) << model.message();
  auto report = baum_welch(data, exact_em_options(15), &*model);
  ASSERT_TRUE(report.ok()) << report.message();
  std::vector<double> ll;
  for (const auto& it : report->iterations) ll.push_back(it.log_likelihood);
  ll.push_back(report->final_log_likelihood);
  for (size_t k = 1; k < ll.size(); ++k)
    EXPECT_GE(ll[k], ll[k - 1] - 1e-9 * std::abs(ll[k - 1])) << "iteration " << k;
  EXPECT_GT(ll.back(), ll.front() + 1.0);  // it did learn something
  EXPECT_EQ(report->floored_variances, 0);
  EXPECT_TRUE(validate(*model).ok()) << validate(*model).message();
}

TEST_P(Training, LogAndScaledForwardBackwardTrainTheSameModel) {
  const auto data = synthetic_sequences(4, 100, 3, 2);
  auto start = initialize_model(data, 3, 2, GetParam(), 3);
  ASSERT_TRUE(start.ok());
  GmmHmm a = *start, b = *start;
  BaumWelchOptions options;
  options.max_iterations = 5;
  options.tolerance = 0;
  options.forward_backward = ForwardBackwardKind::kScaled;
  auto ra = baum_welch(data, options, &a);
  options.forward_backward = ForwardBackwardKind::kLog;
  auto rb = baum_welch(data, options, &b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  for (int k = 0; k < 5; ++k)
    EXPECT_NEAR(ra->iterations[k].log_likelihood, rb->iterations[k].log_likelihood,
                1e-10 * std::abs(rb->iterations[k].log_likelihood));
  EXPECT_LT((a.means - b.means).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((a.transition - b.transition).cwiseAbs().maxCoeff(), 1e-10);
}

TEST_P(Training, UniformTransitionsReduceToAGaussianMixture) {
  // With π and every row of A uniform, frames are independent draws from the mixture
  // Σ_j (1/N) b_j: posteriors and the likelihood are the GMM's, computed here directly.
  const auto data = synthetic_sequences(1, 80, 3, 4);
  auto model = initialize_model(data, 3, 2, GetParam(), 5);
  ASSERT_TRUE(model.ok());
  auto cache = make_gaussian_cache(*model);
  ASSERT_TRUE(cache.ok());
  const Eigen::MatrixXd log_b = state_log_likelihoods(*model, component_log_densities(*cache, data[0]));
  double gmm_ll = 0;
  Eigen::MatrixXd gmm_post(80, 3);
  for (int t = 0; t < 80; ++t) {
    const Eigen::VectorXd p = (log_b.row(t).array().exp() / 3.0).transpose();
    gmm_ll += std::log(p.sum());
    gmm_post.row(t) = p.transpose() / p.sum();
  }
  for (auto* fb : {&forward_backward_log, &forward_backward_scaled}) {
    auto r = (*fb)(log_b, model->initial, model->transition);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->log_likelihood, gmm_ll, 1e-9 * std::abs(gmm_ll));
    EXPECT_LT((r->state_posteriors - gmm_post).cwiseAbs().maxCoeff(), 1e-12);
  }
  // One M-step with A and π held fixed = one EM step of the N·M-component GMM.
  GmmHmm trained = *model;
  BaumWelchOptions options = exact_em_options(1);
  options.update.initial = options.update.transition = false;
  ASSERT_TRUE(baum_welch(data, options, &trained).ok());
  const Eigen::MatrixXd comp = component_log_densities(*cache, data[0]);
  for (int j = 0; j < 3; ++j)
    for (int m = 0; m < 2; ++m) {
      const int k = model->component(j, m);
      Eigen::VectorXd r(80);
      for (int t = 0; t < 80; ++t) r[t] = model->weights(j, m) / 3.0 * std::exp(comp(t, k)) /
                                          (log_b.row(t).array().exp() / 3.0).sum();
      const Eigen::RowVectorXd mean = (r.transpose() * data[0]) / r.sum();
      EXPECT_LT((trained.means.row(k) - mean).cwiseAbs().maxCoeff(), 1e-9) << "component " << k;
    }
}

TEST_P(Training, DegenerateDataTrainWithoutNaNAndReportTheFloors) {
  // A constant dimension, a run of one duplicated frame, and a sequence shorter than N.
  auto data = synthetic_sequences(3, 60, 4, 6);
  for (auto& s : data) s.col(2).setConstant(5.0);
  Eigen::MatrixXd duplicated(40, 4);
  duplicated.rowwise() = data[0].row(3);
  data.push_back(duplicated);
  data.push_back(data[1].topRows(2));
  auto model = initialize_model(data, 4, 2, GetParam(), 9);
  ASSERT_TRUE(model.ok()) << model.message();
  BaumWelchOptions options;
  options.max_iterations = 8;
  options.tolerance = 0;
  auto report = baum_welch(data, options, &*model);
  ASSERT_TRUE(report.ok()) << report.message();
  EXPECT_TRUE(all_finite(*model));
  EXPECT_TRUE(validate(*model).ok()) << validate(*model).message();
  EXPECT_TRUE(std::isfinite(report->final_log_likelihood));
  for (const auto& it : report->iterations) EXPECT_TRUE(std::isfinite(it.log_likelihood));
  // The constant dimension's variance collapses in every live mixture, every iteration.
  EXPECT_GE(report->floored_variances, 8 * 1) << "nothing floored";
  EXPECT_GE(report->iterations.front().floored_variances, 1);
  EXPECT_TRUE(viterbi(*model, data[4]).ok());
}

TEST_P(Training, DeadMixturesAreReseededOrPrunedAndCounted) {
  const auto data = synthetic_sequences(3, 100, 3, 8);
  auto start = initialize_model(data, 2, 3, GetParam(), 1);
  ASSERT_TRUE(start.ok());
  start->means.row(start->component(1, 2)).setConstant(1e3);  // no frame comes near it
  for (auto policy : {DeadMixturePolicy::kReseed, DeadMixturePolicy::kPrune}) {
    GmmHmm m = *start;
    BaumWelchOptions options;
    options.max_iterations = 3;
    options.tolerance = 0;
    options.dead_mixtures = policy;
    auto report = baum_welch(data, options, &m);
    ASSERT_TRUE(report.ok()) << report.message();
    EXPECT_TRUE(validate(m).ok()) << validate(m).message();
    if (policy == DeadMixturePolicy::kReseed) {
      EXPECT_EQ(report->iterations[0].reseeded_mixtures, 1);
      EXPECT_GT(m.weights(1, 2), 0.0);
      EXPECT_LT(m.means.row(m.component(1, 2)).cwiseAbs().maxCoeff(), 100.0);
    } else {
      EXPECT_EQ(report->pruned_mixtures, 1);  // counted once, stays pruned
      EXPECT_EQ(m.weights(1, 2), 0.0);
    }
  }
}

TEST_P(Training, DeterministicForASeedWhateverTheTaskOrder) {
  const auto data = synthetic_sequences(6, 50, 3, 10);
  auto a = initialize_model(data, 3, 2, GetParam(), 42);
  auto b = initialize_model(data, 3, 2, GetParam(), 42);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->means, b->means);
  BaumWelchOptions serial;
  serial.max_iterations = 4;
  BaumWelchOptions reversed = serial;
  reversed.parallel_for = [](int count, const std::function<void(int)>& body) {
    for (int i = count - 1; i >= 0; --i) body(i);
  };
  int progress_calls = 0;
  reversed.progress = [&](const IterationReport& it) {
    EXPECT_EQ(it.iteration, progress_calls++);
    EXPECT_GE(it.seconds, 0.0);
  };
  auto ra = baum_welch(data, serial, &*a);
  auto rb = baum_welch(data, reversed, &*b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_EQ(progress_calls, static_cast<int>(rb->iterations.size()));
  EXPECT_EQ(ra->final_log_likelihood, rb->final_log_likelihood);
  EXPECT_EQ(a->means, b->means);
  for (size_t k = 0; k < a->covariances.size(); ++k) EXPECT_EQ(a->covariances[k], b->covariances[k]);
}

TEST_P(Training, StopsWhenTheRelativeGainFallsBelowTheTolerance) {
  const auto data = synthetic_sequences(3, 100, 3, 12);
  auto model = initialize_model(data, 3, 1, GetParam(), 2);
  ASSERT_TRUE(model.ok());
  BaumWelchOptions options;
  options.max_iterations = 200;
  options.tolerance = 1e-3;
  auto report = baum_welch(data, options, &*model);
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report->converged);
  EXPECT_LT(report->iterations.size(), 200u);
  const double last = report->iterations.back().log_likelihood;
  EXPECT_LT((report->final_log_likelihood - last) / std::abs(last), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(FullAndDiagonal, Training,
                         ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) {
                           return info.param == CovarianceType::kFull ? "Full" : "Diagonal";
                         });

// Pruning the E-step's densities (density_beam) trains the same model as computing them
// all, to rounding; where the certificate refuses it, the sequence is done in full and
// the model is the same bits.
TEST(Training, PrunedDensitiesTrainTheSameModel) {
  // States 20σ apart per dimension: hundreds of nats between their components.
  auto data = synthetic_sequences(4, 150, 6, 3);
  {
    Random rng(4);
    for (auto& X : data) {
      int state = 0;
      for (Eigen::Index t = 0; t < X.rows(); ++t) {
        if (rng.uniform() < 0.1) state = (state + 1) % 3;
        for (Eigen::Index d = 0; d < X.cols(); ++d) X(t, d) = 20.0 * ((state + d) % 3) + rng.normal();
      }
    }
  }
  auto initial = initialize_model(data, 3, 2, CovarianceType::kFull, 5);
  ASSERT_TRUE(initial.ok()) << initial.message();
  for (int contradict = 0; contradict < 2; ++contradict) {
    GmmHmm start = *initial;
    if (contradict) {  // stuck in state 0 whatever the emissions say
      start.initial << 1, 0, 0;
      start.transition.setIdentity();
    }
    BaumWelchOptions options = exact_em_options(4);
    if (contradict) options.update.transition = options.update.initial = false;
    GmmHmm pruned_model = start, full_model = start;
    long pruned = 0;
    int uncertified = 0;
    options.progress = [&](const IterationReport& it) {
      pruned += it.pruned_densities;
      uncertified += it.uncertified_sequences;
    };
    auto a = baum_welch(data, options, &pruned_model);
    options.density_beam = std::numeric_limits<double>::infinity();
    options.progress = nullptr;
    auto b = baum_welch(data, options, &full_model);
    ASSERT_TRUE(a.ok()) << a.message();
    ASSERT_TRUE(b.ok()) << b.message();
    SCOPED_TRACE(contradict ? "transitions contradict the emissions" : "ergodic");
    EXPECT_GT(pruned, 0) << "the data should let it prune";
    if (contradict) EXPECT_GT(uncertified, 0) << "the certificate should refuse some sequences";
    EXPECT_NEAR(a->final_log_likelihood, b->final_log_likelihood, 1e-12 * std::abs(b->final_log_likelihood));
    EXPECT_LT((pruned_model.means - full_model.means).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Training, RejectsDataOfTheWrongDimensionNamingTheSequence) {
  const auto data = synthetic_sequences(2, 30, 3, 1);
  auto model = initialize_model(data, 2, 1, CovarianceType::kDiagonal, 1);
  ASSERT_TRUE(model.ok());
  std::vector<Eigen::MatrixXd> bad = data;
  bad[1] = Eigen::MatrixXd::Zero(5, 4);
  auto r = baum_welch(bad, BaumWelchOptions{}, &*model);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("sequence 1 has 4 dimensions, expected the model's 3"), std::string::npos)
      << r.message();
}

TEST(Viterbi, MatchesExhaustiveSearchOnASmallProblem) {
  Random rng(3);
  const int T = 6, N = 3;
  Eigen::MatrixXd le(T, N), A(N, N);
  Eigen::VectorXd pi(N);
  for (int i = 0; i < N; ++i) {
    pi[i] = rng.uniform(0.1, 1);
    for (int j = 0; j < N; ++j) A(i, j) = rng.uniform(0.1, 1);
    A.row(i) /= A.row(i).sum();
  }
  pi /= pi.sum();
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < N; ++j) le(t, j) = rng.uniform(-4, 0);
  double best = -1e300;
  std::vector<int> best_path, path(T, 0);
  while (true) {
    double v = std::log(pi[path[0]]) + le(0, path[0]);
    for (int t = 1; t < T; ++t) v += std::log(A(path[t - 1], path[t])) + le(t, path[t]);
    if (v > best) best = v, best_path = path;
    int t = 0;
    while (t < T && ++path[t] == N) path[t++] = 0;
    if (t == T) break;
  }
  auto r = viterbi(le, pi, A);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->states, best_path);
  EXPECT_NEAR(r->log_probability, best, 1e-12);
}

}  // namespace
}  // namespace avhmm
