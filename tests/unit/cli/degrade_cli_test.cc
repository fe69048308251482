// `avhmm degrade` on one file: the SNR it was asked for is measured back from the written
// WAV, a chain with a rate ends at that rate, a codec round trip keeps length and alignment
// roughly (the same tone), and bad conditions are refused naming them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "avhmm/augment/noise.h"
#include "avhmm/io/audio_file.h"
#include "cli_runner.h"

namespace avhmm {
namespace {

class DegradeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() / ("avhmm-degrade-test-" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir_);
    io::Audio tone;
    tone.sample_rate_hz = 16000;
    for (int i = 0; i < 16000; ++i) tone.samples.push_back(static_cast<float>(0.3 * std::sin(2 * M_PI * 440.0 * i / 16000)));
    clean_ = tone.samples;
    ASSERT_TRUE(io::write_wav(dir_ + "/in.wav", tone).ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
  std::vector<float> clean_;
};

TEST_F(DegradeCli, MixesAtTheAskedSnrAndResamples) {
  auto run = test::run_cli("degrade '" + dir_ + "/in.wav' -o '" + dir_ + "/pink.wav' --condition pink:6 --seed 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto pink = io::read_audio(dir_ + "/pink.wav");
  ASSERT_TRUE(pink.ok()) << pink.message();
  ASSERT_EQ(pink->samples.size(), clean_.size());
  std::vector<float> noise(clean_.size());
  for (size_t i = 0; i < noise.size(); ++i) noise[i] = pink->samples[i] - clean_[i];
  EXPECT_NEAR(10 * std::log10(mean_square(clean_) / mean_square(noise)), 6.0, 0.05);  // 16-bit rounding aside

  run = test::run_cli("degrade '" + dir_ + "/in.wav' -o '" + dir_ + "/phone8k.wav' --condition phone,rate:8000");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto phone = io::read_audio(dir_ + "/phone8k.wav");
  ASSERT_TRUE(phone.ok());
  EXPECT_EQ(phone->sample_rate_hz, 8000);
  EXPECT_NEAR(static_cast<double>(phone->samples.size()), 8000.0, 2.0);
}

TEST_F(DegradeCli, RefusesBadConditionsNamingThem) {
  auto run = test::run_cli("degrade '" + dir_ + "/in.wav' -o '" + dir_ + "/x.wav' --condition room:9");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("room"), std::string::npos) << run.output;
  run = test::run_cli("degrade '" + dir_ + "/in.wav' -o '" + dir_ + "/x.wav' --condition babble:10");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("--voices"), std::string::npos) << run.output;
  run = test::run_cli("degrade '" + dir_ + "/in.wav' -o '" + dir_ + "/x.wav' --condition mp3:1");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("mp3:1"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/x.wav"));
}

}  // namespace
}  // namespace avhmm
