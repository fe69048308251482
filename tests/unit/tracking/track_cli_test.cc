// `avhmm track` and `avhmm corpus import video` end to end: the CSV layout, the sound track
// at its native rate, clear errors for bad input (file, frame and count named), and a
// corpus made from generated videos that `avhmm train` turns into a model.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli_runner.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "tracking/video_support.h"

namespace avhmm {
namespace {

namespace fs = std::filesystem;


using test::CliRun;
using test::run_cli;

class TrackCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("avhmm-track-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(TrackCli, WritesFrameXYColumnsAndTheAudioAtItsNativeRate) {
  test::TestVideoOptions o;
  o.frames = 45;
  o.marks = 5;
  o.audio_rate_hz = 11025;  // the paper's rate: kept, not resampled
  o.occlusions = {{1, 20, 22}};
  const test::TestVideo video = test::render_test_video(path("take.avi"), o);
  CliRun r = run_cli("track " + video.path + " -o " + path("take.marks.csv") + " --marks 5 --colour green --losses " +
                     path("losses.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mark 2: frames 20-22 lost (interpolated)"), std::string::npos) << r.output;
  auto losses = io::read_csv(path("losses.csv"));
  ASSERT_TRUE(losses.ok()) << losses.message();
  ASSERT_EQ(losses->values.rows(), 1);
  EXPECT_EQ(losses->values.row(0), Eigen::RowVector4d(2, 20, 22, 1));
  auto table = io::read_csv(path("take.marks.csv"));
  ASSERT_TRUE(table.ok()) << table.message();
  const std::vector<std::string> header = {"frame", "x1", "x2", "x3", "x4", "x5", "y1", "y2", "y3", "y4", "y5"};
  EXPECT_EQ(table->header, header);
  ASSERT_EQ(table->values.rows(), 45);
  for (int t = 0; t < 45; ++t) {
    EXPECT_EQ(table->values(t, 0), t);
    if (t < 20 || t > 22)
      for (int m = 0; m < 5; ++m) {
        EXPECT_NEAR(table->values(t, 1 + m), video.truth(t, m), 1.0) << "frame " << t << " mark " << m + 1;
        EXPECT_NEAR(table->values(t, 6 + m), video.truth(t, 5 + m), 1.0) << "frame " << t << " mark " << m + 1;
      }
  }
  auto audio = io::read_audio(path("take.wav"));
  ASSERT_TRUE(audio.ok()) << audio.message();
  EXPECT_EQ(audio->sample_rate_hz, 11025);
  EXPECT_NEAR(audio->samples.size() / 11025.0, 45 / 30.0, 0.05);
}

TEST_F(TrackCli, BadInputNamesTheFileTheFrameAndTheCount) {
  std::ofstream(path("notes.avi")) << "this is not a video\n";
  CliRun r = run_cli("track " + path("notes.avi") + " -o " + path("x.marks.csv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(path("notes.avi") + ": cannot be opened as a video"), std::string::npos) << r.output;

  r = run_cli("track " + path("absent.avi") + " -o " + path("x.marks.csv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("absent.avi: no such file"), std::string::npos) << r.output;

  test::TestVideoOptions o;
  o.frames = 5;
  o.marks = 0;
  const std::string bare = test::render_test_video(path("bare.avi"), o).path;
  r = run_cli("track " + bare + " -o " + path("x.marks.csv") + " --marks 6");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bare.avi: frame 0: found no marks"), std::string::npos) << r.output;

  o.marks = 6;
  const std::string six = test::render_test_video(path("six.avi"), o).path;
  r = run_cli("track " + six + " -o " + path("x.marks.csv") + " --marks 5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("six.avi: frame 0: found 6 marks, expected 5"), std::string::npos) << r.output;

  // The right count with the wrong colour finds nothing, and says so.
  r = run_cli("track " + six + " -o " + path("x.marks.csv") + " --marks 6 --colour blue");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("frame 0: found no marks"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("x.marks.csv")));

  r = run_cli("track " + six + " -o " + path("x.marks.csv") + " --colour purplish");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--colour purplish is not a colour"), std::string::npos) << r.output;

  // A silent video cannot become a corpus entry.
  r = run_cli("corpus import video " + six + " -o " + path("c"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("six.avi: the video has no audio stream"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("c")));
}

TEST_F(TrackCli, TemplateOrderNumbersTheMarksLikeTheTemplate) {
  test::TestVideoOptions o;
  o.frames = 10;
  o.marks = 5;
  const test::TestVideo video = test::render_test_video(path("t.avi"), o);
  // The template lists the true first-frame marks in the order 3, 1, 5, 2, 4, shifted and
  // scaled (only the shape matters).
  const int order[] = {2, 0, 4, 1, 3};
  std::ofstream tpl(path("template.csv"));
  tpl << "x,y\n";
  for (int k : order) tpl << 2 * video.truth(0, k) + 17 << "," << 2 * video.truth(0, 5 + k) - 40 << "\n";
  tpl.close();
  CliRun r = run_cli("track " + video.path + " -o " + path("t.marks.csv") + " --order template --template " +
                     path("template.csv") + " --no-audio -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto table = io::read_csv(path("t.marks.csv"));
  ASSERT_TRUE(table.ok()) << table.message();
  for (int m = 0; m < 5; ++m) {
    EXPECT_NEAR(table->values(9, 1 + m), video.truth(9, order[m]), 0.5) << "template mark " << m + 1;
    EXPECT_NEAR(table->values(9, 6 + m), video.truth(9, 5 + order[m]), 0.5) << "template mark " << m + 1;
  }
}

TEST_F(TrackCli, VideosBecomeACorpusThatTrains) {
  fs::create_directories(path("videos"));
  for (int i = 0; i < 3; ++i) {
    test::TestVideoOptions o;
    o.frames = 60;
    o.marks = 6;
    o.seed = 10 + i;
    o.audio_rate_hz = 16000;
    o.fourcc = i == 2 ? "mp4v" : "MJPG";
    if (i == 1) o.occlusions = {{3, 10, 12}, {0, 30, 44}};  // interpolated, and left missing (nan)
    test::render_test_video(path("videos/take" + std::to_string(i) + (i == 2 ? ".mp4" : ".avi")), o);
  }
  CliRun r = run_cli("corpus import video " + path("videos") + " -o " + path("corpus") +
                     " --names ul,ulr,ll,lll,llr,ur --marks 6 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("take1: mark 4: frames 10-12 lost (interpolated)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("take1: mark 1: frames 30-44 lost (missing"), std::string::npos) << r.output;
  auto info = corpus::read_corpus_info(path("corpus"));
  ASSERT_TRUE(info.ok()) << info.message();
  ASSERT_EQ(info->utterances.size(), 3u);
  EXPECT_EQ(info->utterances[0].id, "take0");
  EXPECT_EQ(info->marks.names[2], "ll");
  EXPECT_NEAR(info->frame_rate_hz, 30, 1e-6);
  for (int i = 0; i < 3; ++i) {
    auto u = corpus::read_utterance(path("corpus"), *info, i);
    ASSERT_TRUE(u.ok()) << u.message();
    EXPECT_EQ(u->faces.rows(), 60);
    EXPECT_EQ(u->audio.sample_rate_hz, 16000);
    EXPECT_EQ(corpus::missing_frames(u->faces).size(), i == 1 ? 15u : 0u);
  }
  r = run_cli("train " + path("corpus") + " -o " + path("model.json") +
              " --states 2 --mixtures 1 --context 1 --components 2 --iterations 3 --threads 1 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("model.json")));
  EXPECT_TRUE(fs::exists(path("model.bin")));
}

}  // namespace
}  // namespace avhmm
