// Agreement with independent implementations on the peers' 123-dimensional data
// (../shared/peers): hmm_numpy.py's per-iteration log-likelihoods from its own k-means
// initial model, and pomegranate's log-likelihood of one sequence under a given model.
// The peers run from here into a temporary PEERS_WORK (about 10 s in all); the tests skip
// when ../shared/peers or Debian's python3 with numpy/scipy/sklearn (pomegranate) is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "avhmm/hmm/baum_welch.h"
#include "hmm_peer_support.h"
#include "hmm_test_data.h"
#include "test_support.h"

namespace avhmm {
namespace {

struct PeerCase {
  const char* name;
  const char* cov;
  int states, mixtures;
};

class NumpyPeer : public ::testing::TestWithParam<PeerCase> {};

// The M-step of hmm_numpy.py: no ridge, no weight floor, variances floored at 1e-10 only,
// no dead-mixture handling.
// The same as exact EM (hmm_test_data.h).
BaumWelchOptions numpy_equivalent_options(int iterations) { return test::exact_em_options(iterations); }

TEST_P(NumpyPeer, PerIterationLogLikelihoodMatchesFor10Iterations) {
  AVHMM_REQUIRE_SHARED("peers/hmm_numpy.py");
  if (!test::python_has("numpy, scipy, sklearn"))
    GTEST_SKIP() << "needs /usr/bin/python3 with numpy, scipy and sklearn (tools/setup.sh)";
  const PeerCase c = GetParam();
  const std::string data = test::peer_hmm_data("1min");
  ASSERT_FALSE(data.empty());
  const std::string init = test::peers_work_dir() + "/init_" + c.name + ".json";
  std::string log;
  const std::string cmd = "/usr/bin/python3 " + test::shared_dir() + "/peers/hmm_numpy.py -N " +
                          std::to_string(c.states) + " -M " + std::to_string(c.mixtures) + " --cov " +
                          c.cov + " --iters 10 --save-init " + init + " " + data + " 2>/dev/null";
  ASSERT_EQ(test::run_command(cmd, &log), 0) << log;
  std::vector<double> expected = test::parse_log_likelihoods(log, "iter");
  const std::vector<double> final_ll = test::parse_log_likelihoods(log, "final");
  ASSERT_EQ(expected.size(), 10u) << log;
  ASSERT_EQ(final_ll.size(), 1u) << log;
  expected.push_back(final_ll[0]);

  auto model = test::read_peer_model(init);
  ASSERT_TRUE(model.has_value());
  const auto sequences = test::read_peer_sequences(data);
  ASSERT_EQ(sequences.size(), 6u);
  for (auto kind : {ForwardBackwardKind::kScaled, ForwardBackwardKind::kLog}) {
    GmmHmm m = *model;
    BaumWelchOptions options = numpy_equivalent_options(10);
    options.forward_backward = kind;
    auto report = baum_welch(sequences, options, &m);
    ASSERT_TRUE(report.ok()) << report.message();
    ASSERT_EQ(report->iterations.size(), 10u);
    double previous = -std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 10; ++k) {
      const double ours = k < 10 ? report->iterations[k].log_likelihood : report->final_log_likelihood;
      EXPECT_NEAR(ours, expected[k], 1e-6 * std::abs(expected[k]))
          << c.name << " iteration " << k << (kind == ForwardBackwardKind::kLog ? " (log)" : " (scaled)");
      EXPECT_GE(ours, previous - 1e-9 * std::abs(previous)) << "LL dropped at iteration " << k;
      previous = ours;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Peers, NumpyPeer,
                         ::testing::Values(PeerCase{"FullN4M2", "full", 4, 2},
                                           PeerCase{"DiagonalN19M3", "diag", 19, 3}),
                         [](const auto& info) { return std::string(info.param.name); });

class PomegranatePeer : public ::testing::TestWithParam<PeerCase> {};

TEST_P(PomegranatePeer, SequenceLogLikelihoodMatches) {
  AVHMM_REQUIRE_SHARED("peers/hmm_pomegranate.py");
  if (!test::python_has("numpy, scipy, sklearn, pomegranate"))
    GTEST_SKIP() << "needs /usr/bin/python3 with pomegranate (Debian python3-pomegranate, tools/setup.sh)";
  const PeerCase c = GetParam();
  const std::string data = test::peer_hmm_data("1min");
  ASSERT_FALSE(data.empty());
  // The given model: the peer's k-means start after 3 of our updates (non-uniform
  // transitions, trained covariances), written in the peers' JSON format.
  const std::string init = test::peers_work_dir() + "/pomegranate_init_" + c.name + ".json";
  std::string log;
  ASSERT_EQ(test::run_command("/usr/bin/python3 " + test::shared_dir() + "/peers/hmm_numpy.py -N " +
                                  std::to_string(c.states) + " -M " + std::to_string(c.mixtures) +
                                  " --cov " + c.cov + " --iters 0 --save-init " + init + " " + data +
                                  " 2>/dev/null",
                              &log),
            0)
      << log;
  auto model = test::read_peer_model(init);
  ASSERT_TRUE(model.has_value());
  ASSERT_TRUE(baum_welch(test::read_peer_sequences(data), numpy_equivalent_options(3), &*model).ok());
  const std::string trained = test::peers_work_dir() + "/pomegranate_model_" + c.name + ".json";
  ASSERT_TRUE(test::write_peer_model(*model, trained));
  const std::string sequence = data + "/seq_003.csv";
  ASSERT_EQ(test::run_command("/usr/bin/python3 " + test::shared_dir() + "/peers/hmm_pomegranate.py -N " +
                                  std::to_string(c.states) + " -M " + std::to_string(c.mixtures) +
                                  " --cov " + c.cov + " --iters 1 --init " + trained + " " + sequence +
                                  " 2>/dev/null",
                              &log),
            0)
      << log;
  const std::vector<double> epochs = test::parse_log_likelihoods(log, "epoch");
  ASSERT_GE(epochs.size(), 1u) << log;  // epoch 0: the given model
  auto X = test::read_peer_csv(sequence);
  ASSERT_TRUE(X.has_value());
  for (auto kind : {ForwardBackwardKind::kScaled, ForwardBackwardKind::kLog}) {
    auto ll = sequence_log_likelihood(*model, *X, kind);
    ASSERT_TRUE(ll.ok()) << ll.message();
    EXPECT_NEAR(*ll, epochs[0], 1e-6 * std::abs(epochs[0]) + 2e-6) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Peers, PomegranatePeer,
                         ::testing::Values(PeerCase{"FullN4M2", "full", 4, 2},
                                           PeerCase{"DiagonalN19M3", "diag", 19, 3}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace avhmm
