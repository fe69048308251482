// `avhmm mfcc` end to end: the CSV it writes equals the library's frames, column names
// with context, and a clear error (non-zero exit, named problem) for every bad input file.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"

namespace avhmm {
namespace {

namespace fs = std::filesystem;


using test::CliRun;
using test::run_cli;

class MfccCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("avhmm-mfcc-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // 1.5 s of a chirp at 16 kHz, written by the tools' own WAV writer.
    io::Audio audio;
    audio.sample_rate_hz = 16000;
    for (int i = 0; i < 24000; ++i) audio.samples.push_back(0.3f * std::sin(0.02f * i + 1e-6f * i * i));
    ASSERT_TRUE(io::write_wav(path("chirp.wav"), audio).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write_bytes(const std::string& name, const std::string& bytes) {
    std::ofstream(path(name), std::ios::binary) << bytes;
  }
  fs::path dir_;
};

TEST_F(MfccCli, WritesTheLibraryFramesWithHeader) {
  CliRun r = run_cli("mfcc " + path("chirp.wav") + " -o " + path("out.csv") + " --c0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Result<io::CsvTable> table = io::read_csv(path("out.csv"));
  ASSERT_TRUE(table.ok()) << table.message();
  ASSERT_EQ(table->header.size(), 13u);
  EXPECT_EQ(table->header[0], "t_s");
  EXPECT_EQ(table->header[1], "c0");
  EXPECT_EQ(table->header[12], "c11");
  Result<io::Audio> audio = io::read_audio(path("chirp.wav"));
  MfccOptions o;
  o.sample_rate_hz = 16000;
  o.include_c0 = true;
  Result<Eigen::MatrixXd> expected = compute_mfcc(audio->samples.data(), audio->samples.size(), o);
  ASSERT_EQ(table->values.rows(), 45);  // ceil(1.5 s · 30)
  ASSERT_EQ(expected->rows(), 45);
  for (Eigen::Index t = 0; t < 45; ++t) {
    EXPECT_NEAR(table->values(t, 0), t / 30.0, 1e-8);  // %.9g
    for (int c = 0; c < 12; ++c)
      EXPECT_NEAR(table->values(t, c + 1), (*expected)(t, c), 1e-8 * std::max(1.0, std::abs((*expected)(t, c))));
  }
}

TEST_F(MfccCli, ContextColumnsAreNamedByOffset) {
  CliRun r = run_cli("mfcc " + path("chirp.wav") + " -o " + path("ctx.csv") + " --context 2 --num-ceps 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Result<io::CsvTable> table = io::read_csv(path("ctx.csv"));
  ASSERT_TRUE(table.ok());
  const std::vector<std::string> want{"t_s",     "c1[t-2]", "c2[t-2]", "c3[t-2]", "c1[t-1]", "c2[t-1]",
                                      "c3[t-1]", "c1[t]",   "c2[t]",   "c3[t]",   "c1[t+1]", "c2[t+1]",
                                      "c3[t+1]", "c1[t+2]", "c2[t+2]", "c3[t+2]"};
  EXPECT_EQ(table->header, want);
  // Column c2[t-1] of row t is c2[t] of row t−1 (edges replicated).
  for (Eigen::Index t = 1; t < table->values.rows(); ++t) EXPECT_EQ(table->values(t, 5), table->values(t - 1, 8));
  EXPECT_EQ(table->values(0, 5), table->values(0, 8));
}

TEST_F(MfccCli, BadInputsFailWithTheReason) {
  const std::string wav = [&] {
    std::ifstream in(path("chirp.wav"), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  write_bytes("empty.wav", "");
  write_bytes("header_only.wav", wav.substr(0, 44));
  write_bytes("truncated.wav", wav.substr(0, 5000));
  write_bytes("text.wav", "this is not audio\n");
  const struct {
    std::string file, extra, expect;
  } cases[] = {
      {"empty.wav", "", "cannot read audio"},
      {"header_only.wav", "", "has no samples"},
      {"truncated.wav", "", "is truncated"},
      {"text.wav", "", "cannot read audio"},
      {"missing.wav", "", "No such file"},
      {"chirp.wav", "--context 40", "longer than the utterance (45 frames)"},
      {"chirp.wav", "--high-freq 9000", "below twice high_freq_hz 9000"},
  };
  for (const auto& c : cases) {
    CliRun r = run_cli("mfcc " + path(c.file) + " -o " + path("bad.csv") + " " + c.extra);
    EXPECT_NE(r.exit_code, 0) << c.file;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.file << ": " << r.output;
    EXPECT_FALSE(fs::exists(path("bad.csv"))) << c.file;
  }
}

}  // namespace
}  // namespace avhmm
