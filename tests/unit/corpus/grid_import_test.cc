// The GRID import of ../shared/data/grid_s1: every utterance with audio and marks aligned
// (same duration within one frame), and exactly the missing frames its SOURCE.txt lists:
// bbizzn, brwg8p, lgbf8n, prii9a frames 0-11; srwi5a, swao7a frame 74 (50 in total).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/importers.h"
#include "corpus/corpus_test_support.h"
#include "test_support.h"

namespace avhmm::corpus {
namespace {

TEST(GridImport, EveryUtteranceAlignedAndTheListedFramesMissing) {
  AVHMM_REQUIRE_SHARED("data/grid_s1/landmarks68");
  test::TempDir out("grid");
  ImportReport report;
  const Status s = import_grid(test::shared_dir() + "/data/grid_s1", out / "grid", false, {}, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.utterances, 400);
  EXPECT_EQ(report.frames, 30000);
  EXPECT_EQ(report.missing, 50);
  auto info = read_corpus_info(out / "grid");
  ASSERT_TRUE(info.ok()) << info.message();
  ASSERT_EQ(info->utterances.size(), 400u);
  EXPECT_EQ(info->frame_rate_hz, 25);
  std::map<std::string, std::vector<int>> missing;
  double worst_offset_s = 0;
  for (int i = 0; i < 400; ++i) {
    auto u = read_utterance(out / "grid", *info, i);  // fails unless aligned within a frame
    ASSERT_TRUE(u.ok()) << u.message();
    const double audio_s = u->audio.samples.size() / u->audio.sample_rate_hz;
    worst_offset_s = std::max(worst_offset_s, std::abs(audio_s - u->faces.rows() / 25.0));
    const std::vector<int> m = missing_frames(u->faces);
    if (!m.empty()) missing[u->info->id] = m;
    // The neutral frames lie in tracked silence.
    ASSERT_FALSE(u->info->neutral_frames.empty()) << u->info->id;
    for (int f : u->info->neutral_frames) EXPECT_TRUE(u->faces.row(f).allFinite()) << u->info->id << " frame " << f;
  }
  EXPECT_LE(worst_offset_s, 1 / 25.0);
  std::vector<int> first12;
  for (int f = 0; f < 12; ++f) first12.push_back(f);
  const std::map<std::string, std::vector<int>> expected = {
      {"bbizzn", first12}, {"brwg8p", first12}, {"lgbf8n", first12},
      {"prii9a", first12}, {"srwi5a", {74}},    {"swao7a", {74}}};
  EXPECT_EQ(missing, expected);
  // The report names them too.
  std::string notes;
  for (const std::string& n : report.notes) notes += n + "\n";
  EXPECT_NE(notes.find("bbizzn: 12 missing frame(s): 0-11"), std::string::npos) << notes;
  EXPECT_NE(notes.find("swao7a: 1 missing frame(s): 74"), std::string::npos) << notes;
  // Marks are the iBUG points: the chin (8) of bbaf2n frame 0 is landmarks68's x8, y8.
  auto u = read_utterance(out / "grid", *info, info->find_utterance("bbaf2n"));
  ASSERT_TRUE(u.ok());
  auto raw = io::read_file(test::shared_dir() + "/data/grid_s1/mouth/bbaf2n.csv");
  ASSERT_TRUE(raw.ok());
  // mouth/bbaf2n.csv row 0: ..., chin_x, chin_y at columns 14, 15 (t_s, frame first).
  const std::string row0 = raw->substr(raw->find("\n0.00,") + 1);
  std::vector<double> cells;
  size_t start = 0;
  for (int c = 0; c < 16; ++c) {
    const size_t comma = row0.find(',', start);
    cells.push_back(std::stod(row0.substr(start, comma - start)));
    start = comma + 1;
  }
  const int chin = info->marks.find("chin");
  EXPECT_DOUBLE_EQ(u->faces(0, info->marks.column(chin, 0)), cells[14]);
  EXPECT_DOUBLE_EQ(u->faces(0, info->marks.column(chin, 1)), cells[15]);
}

}  // namespace
}  // namespace avhmm::corpus
