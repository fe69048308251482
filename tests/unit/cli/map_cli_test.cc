// `avhmm map` end to end: a model in, the same model with a feature mapping out (format
// version 3, the HMM untouched, the provenance saying what was done), which invert runs; and
// refusals naming what is missing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "avhmm/io/audio_file.h"
#include "avhmm/io/model_file.h"
#include "cli_runner.h"

namespace avhmm {
namespace {

class MapCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() / ("avhmm-map-test-" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(dir_ + "/speech");
    for (int s = 0; s < 3; ++s) {
      io::Audio audio;
      audio.sample_rate_hz = 16000;
      for (int i = 0; i < 24000; ++i) {
        const double t = i / 16000.0, f0 = 110 + 20 * s;
        double v = 0;
        for (int h = 1; h < 30; ++h) v += std::sin(2 * M_PI * h * f0 * t) / (1 + std::pow((h * f0 - 800 - 600 * std::sin(3 * t + s)) / 300, 2));
        audio.samples.push_back(static_cast<float>(0.03 * v * (std::sin(2 * M_PI * 1.5 * t) > 0)));
      }
      ASSERT_TRUE(io::write_wav(dir_ + "/speech/s" + std::to_string(s) + ".wav", audio).ok());
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
  const std::string model_ = std::string(AVHMM_SOURCE_DIR) + "/models/live.json";
};

TEST_F(MapCli, WritesTheModelWithAMappingAndNothingElseChanged) {
  auto run = test::run_cli("map '" + model_ + "' '" + dir_ + "/speech' -o '" + dir_ + "/mapped.json' --augment phone " +
                           "--rates 8000 --components 4 --iterations 3 --notice 'Speech: synthetic.' --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("feature mapping of 4 components fitted on 3 files"), std::string::npos) << run.output;
  auto original = io::read_model_file(model_);
  auto mapped = io::read_model_file(dir_ + "/mapped.json");
  ASSERT_TRUE(original.ok() && mapped.ok()) << mapped.message();
  ASSERT_TRUE(mapped->mapping.has_value());
  EXPECT_EQ(mapped->mapping->components(), 4);
  EXPECT_EQ(mapped->mapping->dim(), mapped->mfcc.num_ceps + (mapped->mfcc.include_c0 ? 1 : 0));
  EXPECT_EQ(mapped->av.hmm.means, original->av.hmm.means);
  EXPECT_EQ(mapped->basis.components, original->basis.components);
  EXPECT_NE(mapped->provenance.corpus.find("feature mapping (4 components) on 3 files"), std::string::npos);
  EXPECT_NE(mapped->provenance.notice.find("Speech: synthetic."), std::string::npos);
  EXPECT_NE(test::read_file_bytes(dir_ + "/mapped.json").find("\"version\": 3"), std::string::npos);
  run = test::run_cli("invert '" + dir_ + "/mapped.json' '" + dir_ + "/speech/s1.wav' -o '" + dir_ + "/out.csv'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

TEST_F(MapCli, RefusesWhatItCannotUse) {
  auto run = test::run_cli("map '" + model_ + "' '" + dir_ + "/speech' -o '" + dir_ + "/x.json' --augment babble:10");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("expected --voices DIR"), std::string::npos) << run.output;
  run = test::run_cli("map '" + model_ + "' '" + dir_ + "/nowhere' -o '" + dir_ + "/x.json'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("nowhere: not a folder"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/x.json"));
}

}  // namespace
}  // namespace avhmm
