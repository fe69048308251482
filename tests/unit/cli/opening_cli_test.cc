// `avhmm eval --opening` end to end on a corpus made here: the measured opening is the
// distance of the two lip midpoints resampled to the model's frame times, the level meter is
// the log RMS energy of 25 ms around each frame time, and the r printed is Pearson's r of the
// dumped columns (all checked against computations of this file). A corpus without lip
// midpoints is refused naming what is missing. A sound track delayed by 200 ms is found by
// the offset scan and scored where it belongs with --av-offset-ms.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "cli_runner.h"

namespace avhmm {
namespace {

constexpr double kCorpusFps = 10, kAudioRate = 16000, kSeconds = 3;

double measured(double f) { return 5 + 3 * std::sin(0.5 * f); }  // opening at corpus frame f

// ID.wav + ID.csv: `upper`/`lower` marks (or other names), 30 frames at 10 fps, and audio
// whose loudness follows the opening, `sound_delay_s` later.
void make_source(const std::string& dir, const std::string& upper, const std::string& lower, double sound_delay_s = 0) {
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir + "/u1.csv");
  csv << "frame," << upper << "_x," << upper << "_y," << lower << "_x," << lower << "_y\n";
  for (int f = 0; f < kCorpusFps * kSeconds; ++f) csv << f << ",0,10,0," << 10 + measured(f) << "\n";
  csv.close();
  io::Audio audio;
  audio.sample_rate_hz = kAudioRate;
  for (int n = 0; n < kAudioRate * kSeconds; ++n) {
    const double t = n / kAudioRate;
    audio.samples.push_back(static_cast<float>(0.02 * measured((t - sound_delay_s) * kCorpusFps) * std::sin(2 * M_PI * 220 * t)));
  }
  ASSERT_TRUE(io::write_wav(dir + "/u1.wav", audio).ok());
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) ab += (a[i] - ma) * (b[i] - mb), aa += (a[i] - ma) * (a[i] - ma), bb += (b[i] - mb) * (b[i] - mb);
  return ab / std::sqrt(aa * bb);
}

TEST(EvalOpening, MeasuredOpeningLevelMeterAndRAreWhatTheyClaim) {
  const std::string dir = test::make_temp_dir("avhmm-opening");
  make_source(dir + "/src", "upper_lip_inner_mid", "lower_lip_inner_mid");
  auto imported = test::run_cli("corpus import csv " + dir + "/src -o " + dir + "/c --frame-rate 10");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  const std::string model = std::string(AVHMM_SOURCE_DIR) + "/models/default.json";  // 25 fps
  auto run = test::run_cli("eval " + model + " " + dir + "/c --opening --json --dump " + dir + "/dump");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output.substr(run.output.find('{')));
  EXPECT_EQ(j["measured_lips"], "inner");
  auto table = io::read_csv(dir + "/dump/u1.csv");
  ASSERT_TRUE(table.ok()) << table.message();
  ASSERT_EQ(table->header, (std::vector<std::string>{"t_s", "measured_opening", "estimated_opening", "log_energy"}));
  auto audio = io::read_audio(dir + "/src/u1.wav");
  ASSERT_TRUE(audio.ok());
  std::vector<double> est, mea, lev;
  for (Eigen::Index t = 0; t < table->values.rows(); ++t) {
    const double time = table->values(t, 0);
    EXPECT_NEAR(time, t / 25.0, 1e-9);
    const double f = time * kCorpusFps;  // corpus frame position
    const int i = static_cast<int>(std::floor(f + 1e-9));
    if (i + 1 < kCorpusFps * kSeconds || std::abs(f - i) < 1e-9) {
      const double w = f - i;
      const double expected = w < 1e-9 ? measured(i) : (1 - w) * measured(i) + w * measured(i + 1);
      EXPECT_NEAR(table->values(t, 1), expected, 1e-4) << "frame " << t;  // marks are written with 6 digits
    } else {
      EXPECT_TRUE(std::isnan(table->values(t, 1))) << "frame " << t << " is past the last mark frame";
    }
    // 25 ms = 400 samples centred on the frame time, zeros outside the signal.
    const long centre = std::lround(time * kAudioRate);
    double sum = 0;
    for (long n = centre - 200; n < centre + 200; ++n)
      if (n >= 0 && n < static_cast<long>(audio->samples.size())) sum += double(audio->samples[n]) * audio->samples[n];
    EXPECT_NEAR(table->values(t, 3), 0.5 * std::log(sum / 400 + 1e-10), 1e-6) << "frame " << t;
    if (std::isfinite(table->values(t, 1))) {
      mea.push_back(table->values(t, 1));
      est.push_back(table->values(t, 2));
      lev.push_back(table->values(t, 3));
    }
  }
  ASSERT_GT(mea.size(), 60u);
  EXPECT_EQ(j["utterances"][0]["frames"].get<size_t>(), mea.size());
  // The CSV holds 9 significant digits; r computed from it agrees to about that.
  EXPECT_NEAR(j["utterances"][0]["opening_r"].get<double>(), pearson(est, mea), 1e-6);
  EXPECT_NEAR(j["utterances"][0]["level_r"].get<double>(), pearson(lev, mea), 1e-6);
  EXPECT_GT(j["level_r"].get<double>(), 0.9);  // this audio is loud exactly when the mouth is open
  std::filesystem::remove_all(dir);
}

TEST(EvalOpening, ACorpusWithoutLipMidpointsNamesWhatIsMissing) {
  const std::string dir = test::make_temp_dir("avhmm-opening-bad");
  make_source(dir + "/src", "p1", "p2");
  auto imported = test::run_cli("corpus import csv " + dir + "/src -o " + dir + "/c --frame-rate 10");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  auto run = test::run_cli("eval " + std::string(AVHMM_SOURCE_DIR) + "/models/default.json " + dir + "/c --opening");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("no lip opening"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("2.2 upper_lip_inner_mid"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("8.2 lower_lip_outer_mid"), std::string::npos) << run.output;
  std::filesystem::remove_all(dir);
}

TEST(EvalOpening, TheOffsetScanFindsADelayedSoundTrackAndTheOffsetRescoresIt) {
  const std::string dir = test::make_temp_dir("avhmm-opening-offset");
  make_source(dir + "/src", "upper_lip_inner_mid", "lower_lip_inner_mid", 0.2);
  auto imported = test::run_cli("corpus import csv " + dir + "/src -o " + dir + "/c --frame-rate 10");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  const std::string eval = "eval " + std::string(AVHMM_SOURCE_DIR) + "/models/default.json " + dir + "/c --opening";
  auto scan = test::run_cli(eval + " --scan-offsets 320");
  ASSERT_EQ(scan.exit_code, 0) << scan.output;
  EXPECT_NE(scan.output.find("level meter +200 ms"), std::string::npos) << scan.output;
  EXPECT_NE(scan.output.find("   -320  "), std::string::npos) << scan.output;  // 8 frames of 40 ms each way
  EXPECT_NE(scan.output.find("   +320  "), std::string::npos) << scan.output;
  // At +200 ms: r of the level meter 5 frames on against the measured opening, from the dump.
  auto run = test::run_cli(eval + " --av-offset-ms 190 --json --dump " + dir + "/dump");  // rounds to 5 frames
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output.substr(run.output.find('{')));
  EXPECT_DOUBLE_EQ(j["av_offset_ms"].get<double>(), 200);
  auto table = io::read_csv(dir + "/dump/u1.csv");
  ASSERT_TRUE(table.ok()) << table.message();
  std::vector<double> mea, est, lev;
  for (Eigen::Index t = 0; t + 5 < table->values.rows(); ++t) {
    if (!std::isfinite(table->values(t, 1))) continue;
    mea.push_back(table->values(t, 1));
    est.push_back(table->values(t + 5, 2));
    lev.push_back(table->values(t + 5, 3));
  }
  EXPECT_EQ(j["utterances"][0]["frames"].get<size_t>(), mea.size());
  EXPECT_NEAR(j["utterances"][0]["level_r"].get<double>(), pearson(lev, mea), 1e-6);
  EXPECT_NEAR(j["utterances"][0]["opening_r"].get<double>(), pearson(est, mea), 1e-6);
  EXPECT_GT(j["level_r"].get<double>(), 0.9);
  // Unshifted, the delayed loudness follows the opening much worse.
  auto plain = test::run_cli(eval + " --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const nlohmann::json p = nlohmann::json::parse(plain.output.substr(plain.output.find('{')));
  EXPECT_LT(p["level_r"].get<double>(), j["level_r"].get<double>() - 0.2);
  // The offsets only mean something for the opening score.
  auto wrong = test::run_cli("eval " + std::string(AVHMM_SOURCE_DIR) + "/models/default.json " + dir + "/c --scan-offsets 100");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.output.find("add --opening"), std::string::npos) << wrong.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avhmm
