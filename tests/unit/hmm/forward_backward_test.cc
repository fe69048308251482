// Forward-backward against brute-force path enumeration, log vs scaled, and its failures.
#include "avhmm/hmm/forward_backward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace avhmm {
namespace {

struct Problem {
  Eigen::MatrixXd log_emission;
  Eigen::VectorXd initial;
  Eigen::MatrixXd transition;
};

Problem random_problem(int T, int N, unsigned seed, double emission_spread = 3.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 1.0), e(-emission_spread, 0.0);
  Problem p;
  p.initial.resize(N);
  p.transition.resize(N, N);
  for (int i = 0; i < N; ++i) p.initial[i] = u(rng);
  p.initial /= p.initial.sum();
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) p.transition(i, j) = u(rng);
    p.transition.row(i) /= p.transition.row(i).sum();
  }
  p.log_emission.resize(T, N);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < N; ++j) p.log_emission(t, j) = e(rng);
  return p;
}

// P(O), γ and Σξ by summing over all N^T state paths: an oracle independent of the recursions.
void brute_force(const Problem& p, double* likelihood, Eigen::MatrixXd* gamma, Eigen::MatrixXd* xi) {
  const int T = p.log_emission.rows(), N = p.initial.size();
  std::vector<int> path(T, 0);
  double total = 0;
  *gamma = Eigen::MatrixXd::Zero(T, N);
  *xi = Eigen::MatrixXd::Zero(N, N);
  while (true) {
    double prob = p.initial[path[0]] * std::exp(p.log_emission(0, path[0]));
    for (int t = 1; t < T; ++t)
      prob *= p.transition(path[t - 1], path[t]) * std::exp(p.log_emission(t, path[t]));
    total += prob;
    for (int t = 0; t < T; ++t) (*gamma)(t, path[t]) += prob;
    for (int t = 1; t < T; ++t) (*xi)(path[t - 1], path[t]) += prob;
    int t = 0;
    while (t < T && ++path[t] == N) path[t++] = 0;
    if (t == T) break;
  }
  *likelihood = total;
  *gamma /= total;
  *xi /= total;
}

TEST(ForwardBackward, BothVersionsMatchPathEnumeration) {
  const Problem p = random_problem(6, 3, 7);
  double likelihood;
  Eigen::MatrixXd gamma, xi;
  brute_force(p, &likelihood, &gamma, &xi);
  for (auto* fb : {&forward_backward_log, &forward_backward_scaled}) {
    auto r = (*fb)(p.log_emission, p.initial, p.transition);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(r->log_likelihood, std::log(likelihood), 1e-12);
    EXPECT_LT((r->state_posteriors - gamma).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((r->transition_counts - xi).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ForwardBackward, LogAndScaledAgreeOnLongSequencesAndPosteriorsSumToOne) {
  // 2000 frames with emissions down to e^-300 per frame: P(O) itself is far below 1e-308.
  const Problem p = random_problem(2000, 5, 11, 300.0);
  auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
  auto sc = forward_backward_scaled(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(lg.ok()) << lg.message();
  ASSERT_TRUE(sc.ok()) << sc.message();
  EXPECT_NEAR(lg->log_likelihood, sc->log_likelihood, 1e-10 * std::abs(lg->log_likelihood));
  EXPECT_LT((lg->state_posteriors - sc->state_posteriors).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lg->transition_counts - sc->transition_counts).cwiseAbs().maxCoeff(), 1e-7);
  for (const auto* r : {&*lg, &*sc}) {
    EXPECT_LT((r->state_posteriors.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
    // One transition per frame pair (the scaled ξ are not renormalised per frame).
    EXPECT_NEAR(r->transition_counts.sum(), 1999.0, 1999.0 * 1e-9);
  }
}

TEST(ForwardBackward, ScaledFailsOnUnderflowAndPointsToTheLogVersion) {
  // The only way into the emitting state has probability 1e-320 (a subnormal): the scale
  // factor underflows although the sequence has a finite log-probability.
  const double inf = std::numeric_limits<double>::infinity();
  Problem p;
  p.initial = Eigen::Vector2d(1.0, 0.0);
  p.transition.resize(2, 2);
  p.transition << 1.0, 1e-320, 0.0, 1.0;
  p.log_emission.resize(2, 2);
  p.log_emission << 0.0, -inf, -inf, 0.0;
  auto sc = forward_backward_scaled(p.log_emission, p.initial, p.transition);
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.message().find("underflow"), std::string::npos) << sc.message();
  EXPECT_NE(sc.message().find("forward_backward_log"), std::string::npos) << sc.message();
  auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(lg.ok()) << lg.message();
  EXPECT_NEAR(lg->log_likelihood, std::log(1e-320), 1e-9);
  EXPECT_NEAR(lg->state_posteriors(1, 1), 1.0, 1e-15);
}

TEST(ForwardBackward, RejectsBadInputsWithMessages) {
  const Problem p = random_problem(4, 3, 3);
  Eigen::MatrixXd bad = p.log_emission;
  bad(2, 1) = std::nan("");
  auto r = forward_backward_log(bad, p.initial, p.transition);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("log_emission(2, 1) is NaN"), std::string::npos) << r.message();
  auto shape = forward_backward_scaled(p.log_emission.leftCols(2), p.initial, p.transition);
  ASSERT_FALSE(shape.ok());
  EXPECT_NE(shape.message().find("expected N = 3"), std::string::npos) << shape.message();
  Eigen::MatrixXd impossible = Eigen::MatrixXd::Constant(4, 3, -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(forward_backward_log(impossible, p.initial, p.transition).ok());
  EXPECT_FALSE(forward_backward_scaled(impossible, p.initial, p.transition).ok());
}

TEST(ForwardBackward, SingleFrameGivesNormalisedPriorTimesEmission) {
  Problem p = random_problem(1, 3, 5);
  for (auto* fb : {&forward_backward_log, &forward_backward_scaled}) {
    auto r = (*fb)(p.log_emission, p.initial, p.transition);
    ASSERT_TRUE(r.ok()) << r.message();
    const Eigen::VectorXd joint = p.initial.cwiseProduct(p.log_emission.row(0).transpose().array().exp().matrix());
    EXPECT_NEAR(r->log_likelihood, std::log(joint.sum()), 1e-13);
    EXPECT_LT((r->state_posteriors.row(0).transpose() - joint / joint.sum()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(r->transition_counts.sum(), 0.0);
  }
}

// The audio favours, by e^1000, states the transitions rule out (A has zeros, as trained
// models do): shifted by the frame's best state, the forward pass underflows there; the
// re-shifted frames must match the log domain.
TEST(ForwardBackward, ScaledEmissionsSurviveFramesThatFavourUnreachableStates) {
  Problem p;
  p.initial = Eigen::Vector3d(1.0, 0.0, 0.0);
  p.transition.resize(3, 3);
  p.transition << 0.9, 0.1, 0.0,  //
      0.0, 0.9, 0.1,              //
      0.1, 0.0, 0.9;
  const double far = -1000.0;
  p.log_emission.resize(8, 3);
  p.log_emission << 0, -2, -3,  //
      far, far, 0,              // state 2: unreachable from state 0 in one step
      -1, 0, -2,                //
      0, far, far,              // only state 0: reachable from 2 but not from 1 in one step
      -2, -1, 0,                //
      -1, 0, far,               //
      far, 0, far,              //
      0, -1, -2;
  auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(lg.ok()) << lg.message();
  const Eigen::MatrixXd offset = p.log_emission.transpose();
  const Eigen::MatrixXd shape = Eigen::MatrixXd::Ones(3, 8);
  ScaledRecursions sc;
  const Status status = forward_backward_scaled_emissions(shape, offset, p.initial, p.transition, sc);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_NEAR(sc.log_likelihood, lg->log_likelihood, 1e-9 * std::abs(lg->log_likelihood));
  EXPECT_LT((sc.state_posteriors.transpose() - lg->state_posteriors).cwiseAbs().maxCoeff(), 1e-12);
  // Shape and offset split b_j = shape · e^offset any way: halving the shape, adding log 2.
  ScaledRecursions split;
  ASSERT_TRUE(forward_backward_scaled_emissions(0.5 * shape, offset.array() + std::log(2.0), p.initial,
                                                p.transition, split).ok());
  EXPECT_NEAR(split.log_likelihood, lg->log_likelihood, 1e-9 * std::abs(lg->log_likelihood));
  EXPECT_LT((split.state_posteriors - sc.state_posteriors).cwiseAbs().maxCoeff(), 1e-12);
  // Baum-Welch's version shares the forward pass.
  auto textbook = forward_backward_scaled(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(textbook.ok()) << textbook.message();
  EXPECT_LT((textbook->state_posteriors - lg->state_posteriors).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((textbook->transition_counts - lg->transition_counts).cwiseAbs().maxCoeff(), 1e-9);
}

// The case that looks the same in double precision: the favoured state is reachable, but
// only from a state whose scaled probability underflowed (e^-1000 behind). Re-shifting would
// keep the path 0 → 0 (weight e^-2000) and lose 1 → 2 (e^-1000, the true one): both scaled
// versions must refuse and point to the log domain.
// Both scaled versions refuse `p` (all-ones mixture shapes for the emissions version) and
// point to the log domain, which has the answer.
void ExpectBothScaledVersionsRefuse(const Problem& p) {
  ScaledRecursions sc;
  const Eigen::Index N = p.initial.size(), T = p.log_emission.rows();
  const Status status = forward_backward_scaled_emissions(Eigen::MatrixXd::Ones(N, T), p.log_emission.transpose(),
                                                          p.initial, p.transition, sc);
  ASSERT_FALSE(status.ok()) << "scaled gave gamma_1 = " << sc.state_posteriors.col(1).transpose();
  EXPECT_NE(status.message().find("forward_backward_log"), std::string::npos) << status.message();
  auto textbook = forward_backward_scaled(p.log_emission, p.initial, p.transition);
  ASSERT_FALSE(textbook.ok()) << "scaled gave gamma_1 = " << textbook->state_posteriors.row(1);
  EXPECT_NE(textbook.message().find("forward_backward_log"), std::string::npos) << textbook.message();
}

TEST(ForwardBackward, ScaledRecursionsRefuseStatesLostToUnderflow) {
  Problem p;
  p.initial = Eigen::Vector3d(0.5, 0.5, 0.0);
  p.transition.resize(3, 3);
  p.transition << 1.0, 0.0, 0.0,  // 0 stays
      0.0, 0.5, 0.5,              // 1 → 2 allowed
      0.0, 0.0, 1.0;
  p.log_emission.resize(2, 3);
  p.log_emission << 0, -1000, -1,  // state 1 falls e^-1000 behind state 0
      -2000, -2000, 0;             // state 2 favoured, reachable only through state 1
  auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(lg.ok()) << lg.message();
  EXPECT_NEAR(lg->state_posteriors(0, 1), 1.0, 1e-12);  // the exact answer: 1 → 2
  EXPECT_NEAR(lg->state_posteriors(1, 2), 1.0, 1e-12);
  ExpectBothScaledVersionsRefuse(p);
}

TEST(ForwardBackward, ScaledEmissionsMatchPathEnumeration) {
  const Problem p = random_problem(6, 3, 17);
  double likelihood;
  Eigen::MatrixXd gamma, xi;
  brute_force(p, &likelihood, &gamma, &xi);
  ScaledRecursions sc;
  const Eigen::MatrixXd offset = p.log_emission.transpose();
  ASSERT_TRUE(forward_backward_scaled_emissions(Eigen::MatrixXd::Ones(3, 6), offset, p.initial, p.transition, sc).ok());
  EXPECT_NEAR(sc.log_likelihood, std::log(likelihood), 1e-12);
  EXPECT_LT((sc.state_posteriors.transpose() - gamma).cwiseAbs().maxCoeff(), 1e-12);
}

// The case the support masks cannot see: one state's α̂ underflows while the frame's sum
// stays in range, and the backward pass favours that state beyond double's range. The
// scaled γ₁ would put 1 on state 2; the truth is ⅔ on state 1. The underflow certificate
// refuses it, and the log domain (what every caller falls back to) has the answer.
TEST(ForwardBackward, ScaledRecursionsRefuseAStateLostWhileTheFrameSumStaysInRange) {
  Problem p;
  p.initial = Eigen::Vector3d(0.25, 0.75, 0.0);
  p.transition.resize(3, 3);
  p.transition << 0.0, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0, 0.5, 0.5;
  p.log_emission.resize(3, 3);
  p.log_emission << -700, -300, -720, -720, -700, -300, -300, -700, -720;
  // By hand: the two best paths, (0, 1, 0) with 1/8 and (0, 2, 1) with 1/16 of e^-1700; the
  // rest are e^-20 behind.
  auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
  ASSERT_TRUE(lg.ok()) << lg.message();
  EXPECT_NEAR(lg->state_posteriors(1, 1), 2.0 / 3.0, 1e-8);
  EXPECT_NEAR(lg->state_posteriors(1, 2), 1.0 / 3.0, 1e-8);
  ExpectBothScaledVersionsRefuse(p);
}

// A random search for silent wrong answers: 10^5 small problems with sparse transitions and
// per-frame emission gaps of 300-2000 nats (where states underflow), plus dense ordinary
// ones. Whenever a scaled version answers, its γ (and the textbook version's ξ/T) equal the
// log domain's within 1e-9; ordinary problems must all be answered (the fallback is rare).
TEST(ForwardBackward, RandomSearchFindsNoScaledAnswerThatDiffersFromTheLogDomain) {
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> states(2, 4), frames(2, 6), coin(0, 2);
  std::uniform_real_distribution<double> u(0.0, 1.0), gap(300.0, 2000.0), small(-3.0, 0.0);
  long answered = 0, refused = 0, ordinary_refused = 0, worst_at = -1;
  double worst = 0;
  for (long trial = 0; trial < 100000; ++trial) {
    const bool ordinary = trial % 10 == 0;
    const int N = states(rng), T = frames(rng);
    Problem p;
    p.initial.resize(N);
    p.transition.resize(N, N);
    for (int i = 0; i < N; ++i) p.initial[i] = ordinary || coin(rng) ? u(rng) + 0.01 : 0.0;
    if (p.initial.sum() == 0) p.initial[0] = 1;
    p.initial /= p.initial.sum();
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) p.transition(i, j) = ordinary || coin(rng) ? u(rng) + 0.01 : 0.0;
      if (p.transition.row(i).sum() == 0) p.transition(i, i) = 1;
      p.transition.row(i) /= p.transition.row(i).sum();
    }
    p.log_emission.resize(T, N);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < N; ++j) p.log_emission(t, j) = ordinary ? small(rng) : -gap(rng) * (coin(rng) ? 1.0 : 0.0);
    auto lg = forward_backward_log(p.log_emission, p.initial, p.transition);
    if (!lg.ok()) continue;  // a sequence of zero probability
    ScaledRecursions sc;
    const Status s = forward_backward_scaled_emissions(Eigen::MatrixXd::Ones(N, T), p.log_emission.transpose(),
                                                       p.initial, p.transition, sc);
    auto textbook = forward_backward_scaled(p.log_emission, p.initial, p.transition);
    if (s.ok()) {
      ++answered;
      const double d = (sc.state_posteriors.transpose() - lg->state_posteriors).cwiseAbs().maxCoeff();
      if (d > worst) worst = d, worst_at = trial;
    } else {
      ++refused;
      ordinary_refused += ordinary;
    }
    if (textbook.ok()) {
      const double d = std::max((textbook->state_posteriors - lg->state_posteriors).cwiseAbs().maxCoeff(),
                                (textbook->transition_counts - lg->transition_counts).cwiseAbs().maxCoeff() / T);
      if (d > worst) worst = d, worst_at = trial;
    } else {
      ordinary_refused += ordinary;
    }
  }
  EXPECT_LT(worst, 1e-9) << "trial " << worst_at;
  EXPECT_EQ(ordinary_refused, 0);
  EXPECT_GT(answered, 50000) << refused << " refused";  // the fast path still answers most
}

}  // namespace
}  // namespace avhmm
