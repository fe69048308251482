// `avhmm train --preset NAME` and `--list-presets`: the list names every preset with the
// flags it stands for (the paper's two configurations as the paper gives them, `shipped` as
// tools/make_model.sh trains models/default), a preset trains the same model as its flags
// spelled out, an explicit flag beside a preset wins, and an unknown preset is an error.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace avhmm {
namespace {

// The "= FLAGS" line that --list-presets prints under preset `name` ("" when absent).
std::string listed_flags(const std::string& listing, const std::string& name) {
  std::istringstream in(listing);
  std::string line;
  bool in_preset = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ') in_preset = line == name;
    else if (in_preset && line.rfind("  = ", 0) == 0) return line.substr(4);
  }
  return "";
}

// A command-line fragment as a set of "--flag value" / "--flag" items, so order does not matter.
std::set<std::string> flag_items(const std::string& text) {
  std::istringstream in(text);
  std::set<std::string> items;
  std::string word, current;
  while (in >> word) {
    if (word.rfind("--", 0) == 0) {
      if (!current.empty()) items.insert(current);
      current = word;
    } else {
      current += " " + word;
    }
  }
  if (!current.empty()) items.insert(current);
  return items;
}

nlohmann::json model_info(const std::string& model) {
  const auto run = test::run_cli("info " + model + " --json");
  const size_t start = run.output.find('{');
  if (run.exit_code != 0 || start == std::string::npos) return nlohmann::json();
  return nlohmann::json::parse(run.output.substr(start), nullptr, false);
}

TEST(TrainPresets, ListNamesEveryPresetWithItsFlags) {
  const auto run = test::run_cli("train --list-presets");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The paper (method.md): full N=4 M=2 and diagonal N=19 M=3, tc = 5, K = 2.
  EXPECT_EQ(flag_items(listed_flags(run.output, "paper-full")),
            flag_items("--states 4 --mixtures 2 --covariance full --context 5 --components 2 --iterations 20"))
      << run.output;
  EXPECT_EQ(flag_items(listed_flags(run.output, "paper-diagonal")),
            flag_items("--states 19 --mixtures 3 --covariance diagonal --context 5 --components 2 --iterations 20"))
      << run.output;
  EXPECT_FALSE(listed_flags(run.output, "shipped").empty()) << run.output;
  EXPECT_FALSE(listed_flags(run.output, "best").empty()) << run.output;
  // Each preset has a one-line description under its name.
  for (const std::string name : {"paper-full", "paper-diagonal", "shipped", "best"})
    EXPECT_NE(run.output.find(name + "\n  "), std::string::npos) << name << "\n" << run.output;
}

// `shipped` is the recipe of models/default: the flags of tools/make_model.sh's first train
// command, less what is not a recipe (the split, the output, the notice, --quiet), with
// its ITERATIONS default of 20.
TEST(TrainPresets, ShippedIsTheRecipeMakeModelTrainsTheDefaultWith) {
  const std::string script = test::read_file_bytes(std::string(AVHMM_SOURCE_DIR) + "/tools/make_model.sh");
  const std::string joined = std::regex_replace(script, std::regex("\\\\\n\\s*"), " ");
  std::smatch train;
  ASSERT_TRUE(std::regex_search(joined, train, std::regex("\"\\$CLI\" train \"\\$WORK/grid\" ([^\n]*)"))) << joined;
  std::string flags = train[1];
  flags = std::regex_replace(flags, std::regex("--part \\S+|--every \\S+|-o \\S+|--notice \\S+|--quiet"), "");
  flags = std::regex_replace(flags, std::regex("\"\\$ITERATIONS\""), "20");
  const auto run = test::run_cli("train --list-presets");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(flag_items(listed_flags(run.output, "shipped")), flag_items(flags)) << run.output;
}

class TrainPresetOnCorpus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::make_temp_dir("train_presets");
    const auto corpus = test::run_cli("corpus synth -o " + dir_ + "/c --seed 3 --utterances 6");
    corpus_error_ = corpus.exit_code == 0 ? "" : corpus.output;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  void SetUp() override { ASSERT_EQ(corpus_error_, ""); }
  static test::CliRun train(const std::string& name, const std::string& args) {
    // The synthetic corpus is at 11025 Hz: the preset's 0.9 warp would read the filterbank
    // above its Nyquist frequency, so every run here ends the filterbank at 4.9 kHz.
    return test::run_cli("train " + dir_ + "/c -o " + dir_ + "/" + name + ".json -q --threads 1 --high-freq 4900 " + args);
  }
  static std::string dir_, corpus_error_;
};
std::string TrainPresetOnCorpus::dir_, TrainPresetOnCorpus::corpus_error_;

TEST_F(TrainPresetOnCorpus, APresetTrainsTheModelOfItsFlags) {
  const auto preset = train("preset", "--preset shipped --iterations 2");
  ASSERT_EQ(preset.exit_code, 0) << preset.output;
  const auto spelled = train("spelled", "--states 8 --mixtures 2 --covariance full --context 3 --components 2 --c0 "
                                         "--adapt-seconds 2 --smoothing 1 --augment-warp 0.9,1.1 --seed 3 "
                                         "--iterations 2 --kernel portable");
  ASSERT_EQ(spelled.exit_code, 0) << spelled.output;
  EXPECT_EQ(test::read_file_bytes(dir_ + "/preset.bin"), test::read_file_bytes(dir_ + "/spelled.bin"));
  const nlohmann::json info = model_info(dir_ + "/preset.json");
  ASSERT_TRUE(info.is_object());
  EXPECT_EQ(info["states"], 8);
  EXPECT_EQ(info["mixtures"], 2);
  EXPECT_EQ(info["context"], 3);
  EXPECT_EQ(info["mfcc"]["include_c0"], true);
  EXPECT_EQ(info["normalization_adapt"]["time_constant_s"], 2.0);
  EXPECT_EQ(info["smoothing_sigma_frames"], 1.0);
  EXPECT_EQ(info["provenance"]["seed"], 3);
  EXPECT_NE(info["provenance"]["corpus"].get<std::string>().find("warped by 0.9, 1.1"), std::string::npos);
  // Without the preset the same command trains the defaults (N=4, tc=5, no smoothing).
  const auto plain = train("plain", "--iterations 2");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const nlohmann::json defaults = model_info(dir_ + "/plain.json");
  EXPECT_EQ(defaults["states"], 4);
  EXPECT_EQ(defaults["context"], 5);
}

TEST_F(TrainPresetOnCorpus, AnExplicitFlagWinsOverThePresets) {
  const auto run = train("override", "--preset shipped --states 3 --smoothing 0 --context 2 --iterations 1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json info = model_info(dir_ + "/override.json");
  ASSERT_TRUE(info.is_object());
  EXPECT_EQ(info["states"], 3);
  EXPECT_EQ(info["context"], 2);
  EXPECT_EQ(info["smoothing_sigma_frames"], 0.0);
  EXPECT_EQ(info["mixtures"], 2);                   // still the preset's
  EXPECT_EQ(info["mfcc"]["include_c0"], true);      // still the preset's
  EXPECT_EQ(info["provenance"]["iterations"], 1);   // the explicit --iterations
  // Order does not matter: a flag before --preset wins as well.
  const auto before = train("before", "--states 3 --preset paper-full --iterations 1");
  ASSERT_EQ(before.exit_code, 0) << before.output;
  EXPECT_EQ(model_info(dir_ + "/before.json")["states"], 3);
  EXPECT_EQ(model_info(dir_ + "/before.json")["context"], 5);
}

TEST_F(TrainPresetOnCorpus, AnUnknownPresetIsAnErrorNamingTheChoices) {
  const auto run = train("unknown", "--preset papr-full");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("papr-full"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("paper-full"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/unknown.json"));
}

}  // namespace
}  // namespace avhmm
