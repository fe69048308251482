// `corpus import landmarks68` of ../shared/data/talking_pd: 11 clips of 9 speakers at 30 and
// 25 fps become one 25 fps corpus; a 30 fps clip's marks are the linear interpolation of its
// CSV rows at t = k / 25 (computed here from the CSV itself), video frames past the end of the
// audio are dropped and reported, and mixed rates without --frame-rate are refused naming them.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "corpus/corpus_test_support.h"
#include "test_support.h"

namespace avhmm::corpus {
namespace {

// Row `frame` of a landmarks68 CSV: x and y of iBUG point `point`.
std::pair<double, double> csv_point(const std::string& text, int frame, int point) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::vector<double> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(std::stod(cell));
    if (static_cast<int>(cells[1]) == frame) return {cells[3 + 2 * point], cells[4 + 2 * point]};
  }
  ADD_FAILURE() << "no frame " << frame;
  return {0, 0};
}

TEST(Landmarks68Import, TalkingPdBecomesOne25FpsCorpusOfNineSpeakers) {
  AVHMM_REQUIRE_SHARED("data/talking_pd/speakers.txt");
  const std::string source = test::shared_dir() + "/data/talking_pd";
  test::TempDir out("tpd");
  ImportReport report;
  const Status mixed = import_landmarks68(source, out / "mixed", false, {}, &report);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.message().find("different frame rates (25, 30 fps)"), std::string::npos) << mixed.message();
  EXPECT_NE(mixed.message().find("--frame-rate"), std::string::npos) << mixed.message();

  Landmarks68ImportOptions options;
  options.frame_rate_hz = 25;
  const Status s = import_landmarks68(source, out / "tpd", false, options, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.utterances, 11);
  EXPECT_EQ(report.missing, 0);
  auto info = read_corpus_info(out / "tpd");
  ASSERT_TRUE(info.ok()) << info.message();
  EXPECT_EQ(info->frame_rate_hz, 25);
  std::set<std::string> speakers;
  for (const UtteranceInfo& u : info->utterances) speakers.insert(u.speaker);
  EXPECT_EQ(speakers.size(), 9u);
  std::string notes;
  for (const std::string& n : report.notes) notes += n + "\n";
  // obama_clip1: 602 frames at 30 fps (20.067 s) over 20.011 s of audio.
  EXPECT_NE(notes.find("obama_clip1: 2 frame(s) past the end of the audio"), std::string::npos) << notes;
  EXPECT_NE(notes.find("obama_clip1: 602 frames at 30 fps resampled to 500 at 25 fps"), std::string::npos) << notes;
  for (int i = 0; i < static_cast<int>(info->utterances.size()); ++i) {
    auto u = read_utterance(out / "tpd", *info, i);  // fails unless audio and marks agree within a frame
    ASSERT_TRUE(u.ok()) << u.message();
    if (u->info->id == "hill_clip1") EXPECT_EQ(u->faces.rows(), 200);  // 25 fps already: unchanged
  }
  auto u = read_utterance(out / "tpd", *info, info->find_utterance("obama_clip1"));
  ASSERT_TRUE(u.ok()) << u.message();
  EXPECT_EQ(u->faces.rows(), 500);
  auto text = io::read_file(source + "/landmarks68/obama_clip1.csv");
  ASSERT_TRUE(text.ok());
  const int lower = info->marks.find("lower_lip_inner_mid");  // iBUG 66
  for (int k : {0, 1, 7, 499}) {
    const double x = k * 30.0 / 25.0;  // source frame position
    const int i = static_cast<int>(std::floor(x + 1e-12));
    const double w = x - i;
    const auto a = csv_point(*text, i, 66), b = csv_point(*text, w > 1e-12 ? i + 1 : i, 66);
    EXPECT_NEAR(u->faces(k, info->marks.column(lower, 0)), (1 - w) * a.first + w * b.first, 1e-9) << "frame " << k;
    EXPECT_NEAR(u->faces(k, info->marks.column(lower, 1)), (1 - w) * a.second + w * b.second, 1e-9) << "frame " << k;
  }
}

TEST(Landmarks68Import, AFolderWithoutSpeakersTxtNamesTheFile) {
  test::TempDir dir("l68-bad");
  std::filesystem::create_directories(dir / "src/landmarks68");
  std::filesystem::create_directories(dir / "src/audio");
  ASSERT_TRUE(io::write_file_atomic(dir / "src/landmarks68/a.csv", "t_s,frame\n").ok());
  const Status s = import_landmarks68(dir / "src", dir / "out", false, {}, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("speakers.txt"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("speaker and frame rate"), std::string::npos) << s.message();
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace avhmm::corpus
