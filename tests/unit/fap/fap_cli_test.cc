// `avhmm fap` end to end: writes .fap streams that the core reads back, `fap info` reads
// another tool's file with out-of-range values and FAP 1/2 entries (warnings, exit 0), and
// bad input (wrong mask length, a non-finite value, a model without a FAP mapping) ends
// with a clear message and a non-zero exit code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_runner.h"
#include "avhmm/fap/fap_stream.h"
#include "test_support.h"

namespace avhmm {
namespace {

namespace fs = std::filesystem;


using test::CliRun;
using test::run_cli;

class FapCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("avhmm_fap_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  static std::string mask(int length, int on) {
    std::string m;
    for (int i = 1; i <= length; ++i) m += std::string(i == on ? "1" : "0") + (i < length ? " " : "\n");
    return m;
  }
  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  fs::path dir_;
};

TEST_F(FapCli, FromMarksWritesAStreamTheCoreReads) {
  // A mouth opening over 10 frames, GRID mouth-subset names, pixels (y down).
  std::string csv = "t_s,lcorner_R_x,lcorner_R_y,lcorner_L_x,lcorner_L_y,ulip_outer_x,ulip_outer_y,llip_outer_x,llip_outer_y,chin_x,chin_y\n";
  for (int t = 0; t < 10; ++t) {
    const double open = 0.8 * t;
    csv += std::to_string(t / 25.0) + ",100,200,140,200,120,194," + "120," + std::to_string(206 + open) + ",120," +
           std::to_string(230 + open) + "\n";
  }
  const std::string marks = write("marks.csv", csv);
  CliRun run = run_cli("fap from-marks auto " + marks + " -o " + (dir_ / "a.fap").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("MNS0 16 (mns0_per_mw0)"), std::string::npos) << run.output;  // 0.40 × MW0 40
  Result<FapStream> stream = parse_fap_text(read("a.fap"), "a.fap");
  ASSERT_TRUE(stream.ok()) << stream.message();
  ASSERT_EQ(stream->frames.size(), 10u);
  EXPECT_DOUBLE_EQ(stream->frame_rate_hz, 25);
  // open_jaw of the last frame: 7.2 px / (16 / 1024) = 460.8 → 461.
  EXPECT_EQ(stream->frames[9].value[3 - 1], 461);
  // The same through a mapping file.
  ASSERT_EQ(run_cli("fap mapping " + marks + " -o " + (dir_ / "map.json").string()).exit_code, 0);
  ASSERT_EQ(run_cli("fap from-marks " + (dir_ / "map.json").string() + " " + marks + " -o " + (dir_ / "b.fap").string()).exit_code, 0);
  EXPECT_EQ(read("a.fap"), read("b.fap"));
  run = run_cli("fap info " + (dir_ / "a.fap").string());
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.output.find("fap 3 open_jaw frames 10 min 0 max 461"), std::string::npos) << run.output;
}

TEST_F(FapCli, InfoWarnsAboutValuesOutOfRangeAndListsVisemesAndExpressions) {
  // Xface's layout: comment, header, then mask and value lines (FAP 1 takes four numbers,
  // FAP 2 six). Mask lines are 3, 5, 7, 9; value lines 4, 6, 8, 10.
  auto flags = [](std::initializer_list<int> ids) {
    std::string m;
    for (int i = 1; i <= 68; ++i) m += std::string(std::find(ids.begin(), ids.end(), i) != ids.end() ? "1" : "0") + (i < 68 ? " " : "\n");
    return m;
  };
  const std::string path = write("joy.fap", "# another tool\n2.1 joy 25 4\n" + flags({1, 3}) + "0 3 7 20 1 100\n" + flags({1, 3}) +
                                                "1 3 7 20 1 -5\n" + flags({2, 3}) + "2 1 40 0 0 0 1 1500\n" + flags({3}) + "3 -2\n");
  CliRun run = run_cli("fap info " + path);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("warning: FAP 3 open_jaw: 3 values outside [0, 1080], kept (first -5 at " + path + ":6)"),
            std::string::npos) << run.output;
  EXPECT_NE(run.output.find("warnings 1\n"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("fap 3 open_jaw frames 4 min -5 max 1500"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("fap 1 viseme frames 2\n"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("viseme frames 0-1 select1 3 select2 7 blend 20 def 1\n"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("expression frames 2 select1 1 intensity1 40 select2 0 intensity2 0 init_face 0 def 1\n"),
            std::string::npos) << run.output;
}

TEST_F(FapCli, BadInputEndsWithAClearMessage) {
  CliRun run = run_cli("fap info " + write("short.fap", "2.1 x 25 1\n" + mask(60, 3) + "0 100\n"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("avhmm fap: "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("short.fap:2: mask of frame 0 has 60 flags, expected 68"), std::string::npos) << run.output;

  run = run_cli("fap info " + write("nan.fap", "2.1 x 25 1\n" + mask(68, 3) + "0 nan\n"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("nan.fap:3: \"nan\" is not a finite number (FAP 3 open_jaw, expected an integer)"), std::string::npos)
      << run.output;

  const std::string marks = write("m.csv", "t_s,chin_x,chin_y,lcorner_L_x,lcorner_L_y,lcorner_R_x,lcorner_R_y\n0,1,2,3,4,0,4\n");
  run = run_cli("fap from-marks " + write("model.json", R"({"format": {"name": "avhmm-model", "version": 1}, "hmm": {}})") + " " + marks +
                " -o " + (dir_ / "x.fap").string());
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("has no FAP mapping"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.fap"));

  run = run_cli("fap from-marks auto " + write("nomarks.csv", "t_s,a,b\n0,1,2\n") + " -o " + (dir_ / "y.fap").string());
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("no NAME_x/NAME_y mark columns"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace avhmm
