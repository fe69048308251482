// The shipped default model: it loads, and tools/make_model.sh rebuilds it byte for byte
// from sources (issue: a clean clone reproduces models/default.*).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <cmath>

#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "cli_runner.h"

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

// Inverts `samples` at 11025 Hz with the default model; returns the exit code and output.
test::CliRun invert_samples(const std::string& dir, const std::string& name, std::vector<float> samples) {
  io::Audio audio;
  audio.sample_rate_hz = 11025;
  audio.samples = std::move(samples);
  EXPECT_TRUE(io::write_wav(dir + "/" + name + ".wav", audio).ok());
  return test::run_cli(std::string("invert ") + AVHMM_SOURCE_DIR + "/models/default.json " + dir + "/" + name +
                       ".wav -o " + dir + "/" + name + ".csv");
}

TEST(DefaultModel, SilenceAndClippedAudioGiveFiniteTracks) {
  const std::string dir = test::make_temp_dir("avhmm-bad-audio");
  std::vector<float> clipped(11025 * 2);
  for (size_t i = 0; i < clipped.size(); ++i) clipped[i] = std::sin(0.05 * i) > 0 ? 1.0f : -1.0f;  // full-scale square
  for (const auto& [name, samples] : {std::pair<std::string, std::vector<float>>{"silence", std::vector<float>(11025 * 2, 0.f)},
                                      {"clipped", clipped}}) {
    const auto run = invert_samples(dir, name, samples);
    ASSERT_EQ(run.exit_code, 0) << name << ": " << run.output;
    auto track = io::read_csv(dir + "/" + name + ".csv");
    ASSERT_TRUE(track.ok()) << track.message();
    EXPECT_EQ(track->values.rows(), 60) << name;  // 2 s at 30 fps
    EXPECT_TRUE(track->values.allFinite()) << name;
  }
  std::filesystem::remove_all(dir);
}

TEST(DefaultModel, AudioShorterThanTheContextWindowIsAClearError) {
  const std::string dir = test::make_temp_dir("avhmm-short-audio");
  // 0.2 s = 6 frames at 30 fps, fewer than the 2·tc + 1 = 11 frames of the context window.
  const auto run = invert_samples(dir, "short", std::vector<float>(2205, 0.1f));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("longer than the utterance"), std::string::npos) << run.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avhmm
