// The whole native pipeline on real data (GRID speaker s1 from ../shared): import, train,
// eval with every method, invert batch / streaming / FAPs. Reduced sizes keep it fast;
// the full experiment is in docs/reproduction.md.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "test_support.h"

namespace avhmm {
namespace {

class GridPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::shared_dir().empty() || !std::filesystem::exists(test::shared_dir() + "/data/grid_s1")) return;
    dir_ = test::make_temp_dir("avhmm-grid");
    const auto imported = test::run_cli("corpus import grid " + test::shared_dir() + "/data/grid_s1 -o " + dir_ + "/grid");
    ASSERT_EQ(imported.exit_code, 0) << imported.output;
    // Train on every 5th utterance (80), test on a disjoint 80 (offset 1).
    const auto trained = test::run_cli("train " + dir_ + "/grid -o " + dir_ + "/model.json --part test --every 5 " +
                                       "--iterations 4 --quiet");
    ASSERT_EQ(trained.exit_code, 0) << trained.output;
  }
  static void TearDownTestSuite() {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  void SetUp() override { AVHMM_REQUIRE_SHARED("data/grid_s1"); }

  static nlohmann::json eval(const std::string& extra) {
    const auto run = test::run_cli("eval " + dir_ + "/model.json " + dir_ + "/grid --part test --every 5 --offset 1 --json " + extra);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return nlohmann::json::parse(run.output.substr(run.output.find('{')));
  }

  static std::string dir_;
};
std::string GridPipeline::dir_;

TEST_F(GridPipeline, HmmInversionPredictsHeldOutLipsAndBeatsViterbi) {
  const auto hmmi = eval("--method hmmi");
  const auto mmse = eval("--method mmse");
  const auto viterbi = eval("--method viterbi");
  EXPECT_EQ(hmmi["utterances"].size(), 80u);
  EXPECT_GT(hmmi["acc"].get<double>(), 0.6) << hmmi.dump();
  EXPECT_LT(hmmi["amse"].get<double>(), 0.7);
  // ../shared/method.md: HMMI and MMSE agree closely; both beat Viterbi state means clearly.
  EXPECT_NEAR(hmmi["acc"].get<double>(), mmse["acc"].get<double>(), 0.02);
  EXPECT_GT(hmmi["acc"].get<double>(), viterbi["acc"].get<double>() + 0.1);
}

TEST_F(GridPipeline, StreamingWithTheDefaultLagStaysCloseToBatch) {
  const auto batch = eval("");
  const auto streaming = eval("--streaming");
  EXPECT_NEAR(streaming["acc"].get<double>(), batch["acc"].get<double>(), 0.02);
}

TEST_F(GridPipeline, InvertStreamingBeyondTheUtteranceEqualsBatchAndWritesFaps) {
  const std::string wav = test::shared_dir() + "/data/grid_s1/audio/bbaf2n.wav";
  const std::string model = dir_ + "/model.json";
  ASSERT_EQ(test::run_cli("invert " + model + " " + wav + " -o " + dir_ + "/batch.csv --fap " + dir_ + "/out.fap").exit_code, 0);
  const auto streamed = test::run_cli("invert " + model + " " + wav + " -o " + dir_ + "/stream.csv --streaming --lag 1000");
  ASSERT_EQ(streamed.exit_code, 0) << streamed.output;
  EXPECT_EQ(test::read_file_bytes(dir_ + "/batch.csv"), test::read_file_bytes(dir_ + "/stream.csv"));
  const std::string csv = test::read_file_bytes(dir_ + "/batch.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,v1,v2");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 76);  // header + 75 frames of 3 s at 25 fps
  const auto info = test::run_cli("fap info " + dir_ + "/out.fap");
  EXPECT_EQ(info.exit_code, 0) << info.output;
}

TEST_F(GridPipeline, BadInputsGetClearErrors) {
  const std::string model = dir_ + "/model.json";
  const auto missing = test::run_cli("invert " + model + " /nonexistent.wav -o " + dir_ + "/x.csv");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("/nonexistent.wav"), std::string::npos) << missing.output;
  const auto no_model = test::run_cli("eval " + dir_ + "/nomodel.json " + dir_ + "/grid");
  EXPECT_NE(no_model.exit_code, 0);
  EXPECT_NE(no_model.output.find("nomodel"), std::string::npos) << no_model.output;
}

}  // namespace
}  // namespace avhmm
