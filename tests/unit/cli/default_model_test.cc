// The shipped default model: it loads, and tools/make_model.sh rebuilds it byte for byte
// from sources (issue: a clean clone reproduces models/default.*).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/cli_support.h"

namespace avhmm {
namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run_make_model(const std::string& out, const std::string& work, const std::string& sizes) {
  const std::string command = sizes + " CLI=" + AVHMM_CLI_PATH + " OUT=" + out + " WORK=" + work + " " +
                              AVHMM_SOURCE_DIR + "/tools/make_model.sh > " + work + ".log 2>&1";
  return std::system(command.c_str());
}

TEST(DefaultModel, LoadsAndDescribesItself) {
  const auto info = test::run_cli(std::string("info ") + AVHMM_SOURCE_DIR + "/models/default.json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("N=4 states, M=2 mixtures, full covariance"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("context tc=5"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("FAPs:"), std::string::npos) << info.output;
}

TEST(DefaultModel, RebuildsByteForByteFromSources) {
  const std::string dir = test::make_temp_dir("avhmm-default-model");
  ASSERT_EQ(run_make_model(dir + "/default.json", dir + "/work", ""), 0) << read_bytes(dir + "/work.log");
  const std::string shipped = std::string(AVHMM_SOURCE_DIR) + "/models/default";
  EXPECT_TRUE(read_bytes(dir + "/default.json") == read_bytes(shipped + ".json"))
      << "models/default.json differs from what tools/make_model.sh builds: run `make model` and commit";
  EXPECT_TRUE(read_bytes(dir + "/default.bin") == read_bytes(shipped + ".bin"))
      << "models/default.bin differs from what tools/make_model.sh builds: run `make model` and commit";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avhmm
