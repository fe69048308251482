// `avhmm info` and `avhmm loglik` on model files written by avhmm: info reports the
// model's contents and the loader's error for a damaged file (naming the file); loglik
// matches a forward recursion in plain probabilities computed here, independently of the
// hmm area's log-domain code.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "avhmm/io/model_file.h"
#include "random_model.h"

namespace avhmm {
namespace {

namespace fs = std::filesystem;


using test::CliRun;
using test::run_cli;

// log P(O | λ) by the forward recursion in probabilities (fine for a few frames).
double naive_log_likelihood(const GmmHmm& hmm, const Eigen::MatrixXd& x) {
  const int n = hmm.num_states(), m = hmm.num_mixtures(), d = hmm.dim();
  auto emission = [&](int j, const Eigen::VectorXd& o) {
    double b = 0;
    for (int k = 0; k < m; ++k) {
      const Eigen::MatrixXd& s = hmm.covariances[hmm.component(j, k)];
      const Eigen::VectorXd diff = o - hmm.means.row(hmm.component(j, k)).transpose();
      const double quad = diff.dot(s.llt().solve(diff));
      b += hmm.weights(j, k) * std::exp(-0.5 * (d * std::log(2 * M_PI) + std::log(s.determinant()) + quad));
    }
    return b;
  };
  Eigen::VectorXd alpha(n);
  for (int j = 0; j < n; ++j) alpha[j] = hmm.initial[j] * emission(j, x.row(0).transpose());
  for (int t = 1; t < x.rows(); ++t) {
    const Eigen::VectorXd prev = alpha;
    for (int j = 0; j < n; ++j) alpha[j] = prev.dot(hmm.transition.col(j)) * emission(j, x.row(t).transpose());
  }
  return std::log(alpha.sum());
}

class ModelCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("avhmm_model_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    model_ = test::random_model(CovarianceType::kFull, 3, 2, 2, 0, 2, 21);
    test::add_fap_mapping(model_, 21);
    model_.provenance.corpus = "corpora/unit";
    path_ = (dir_ / "m.json").string();
    ASSERT_TRUE(io::write_model_file(path_, model_).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Model model_;
  std::string path_;
};

TEST_F(ModelCli, InfoDescribesTheModel) {
  const CliRun run = run_cli("info " + path_);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("N=3 states, M=2 mixtures, full covariance, D=4 (audio 2 + visual 2)"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("context tc=0"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("K=2 components over 7 marks"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("feature points, FAPs [3,"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("corpus corpora/unit, seed 21, 7 iterations"), std::string::npos) << run.output;

  const CliRun json = run_cli("info --json " + path_);
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const nlohmann::json summary = nlohmann::json::parse(json.output, nullptr, false);
  ASSERT_FALSE(summary.is_discarded()) << json.output;
  EXPECT_EQ(summary["states"], 3);
  EXPECT_EQ(summary["covariance"], "full");
  EXPECT_EQ(summary["provenance"]["seed"], 21);
  EXPECT_EQ(summary["context"], 0);
  EXPECT_TRUE(summary["lag_frames"].is_null());
  // 30 fps, window two hops: latency = (L 2 + F 0 + 1) / 30 s.
  EXPECT_NE(run.output.find("lag L=2 (the engine's default), algorithmic latency 100 ms, history H=10, 5 EM iterations per frame"),
            std::string::npos) << run.output;
}

TEST_F(ModelCli, InfoGivesALiveModelsContextLagAndLatency) {
  // A live model: 2 past frames, none ahead, lag 1 → (1 + 0 + 1) / 30 s = 67 ms.
  Model live = test::random_model(CovarianceType::kFull, 3, 2, 2, 1, 2, 22);  // 3 stacked frames
  live.context = {2, 0};
  live.inversion.lag_frames = 1;
  live.inversion.history_frames = 0;
  live.inversion.iterations = 1;
  const std::string path = (dir_ / "live.json").string();
  ASSERT_TRUE(io::write_model_file(path, live).ok());
  const CliRun run = run_cli("info " + path);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("context P=2 past, F=0 future frames"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("lag L=1 (the model's), algorithmic latency 67 ms, history H=0, 1 EM iteration per frame"),
            std::string::npos) << run.output;
  const nlohmann::json summary = nlohmann::json::parse(run_cli("info --json " + path).output, nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  EXPECT_EQ(summary["context"], nlohmann::json({{"past", 2}, {"future", 0}}));
  EXPECT_EQ(summary["context_past"], 2);
  EXPECT_EQ(summary["context_future"], 0);
  EXPECT_EQ(summary["lag_frames"], 1);
}

TEST_F(ModelCli, InfoNamesTheFileAndFieldOfADamagedModel) {
  // Cut the blob short: the loader must refuse, and the CLI say which file.
  const std::string blob = (dir_ / "m.bin").string();
  fs::resize_file(blob, fs::file_size(blob) - 16);
  const CliRun run = run_cli("info " + path_);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("avhmm info: " + path_ + ": blob is "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("blob.byte_length says"), std::string::npos) << run.output;
  fs::remove(blob);
  EXPECT_NE(run_cli("info " + path_).output.find("(the blob of " + path_ + ")"), std::string::npos);
}

TEST_F(ModelCli, LoglikMatchesAForwardRecursionInProbabilities) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 2.0);
  std::vector<Eigen::MatrixXd> sequences;
  std::vector<std::string> files;
  for (int s = 0; s < 2; ++s) {
    sequences.push_back(Eigen::MatrixXd::NullaryExpr(4 + s, 4, [&] { return g(rng); }));
    files.push_back((dir_ / ("seq_" + std::to_string(s) + ".csv")).string());
    std::ofstream out(files.back());
    if (s == 1) out << "a,b,c,d\n";  // a header row is optional
    out.precision(17);
    for (int t = 0; t < sequences[s].rows(); ++t)
      for (int c = 0; c < 4; ++c) out << sequences[s](t, c) << (c < 3 ? "," : "\n");
  }
  const CliRun run = run_cli("loglik " + path_ + " " + dir_.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::istringstream lines(run.output);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "file,frames,log_likelihood");
  for (int s = 0; s < 2; ++s) {
    ASSERT_TRUE(std::getline(lines, line));
    const std::string prefix = files[s] + "," + std::to_string(sequences[s].rows()) + ",";
    ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
    const double value = std::stod(line.substr(prefix.size()));
    const double expected = naive_log_likelihood(model_.av.hmm, sequences[s]);
    EXPECT_NEAR(value, expected, 1e-9 * std::abs(expected)) << files[s];
  }
  const CliRun wrong = run_cli("loglik " + path_ + " " + (dir_ / "m.json").string());
  EXPECT_NE(wrong.exit_code, 0);
}

}  // namespace
}  // namespace avhmm
