// The corpus layout's reading and writing, and bad input: every failure names the file and
// the problem, and nothing already on disk is lost.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "avhmm/corpus/basis_json.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/io/audio_file.h"
#include "corpus/corpus_test_support.h"

namespace avhmm::corpus {
namespace {

using test::TempDir;

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

void write_tone(const std::string& path, double seconds, double rate = 8000) {
  io::Audio a;
  a.sample_rate_hz = rate;
  for (int i = 0; i < static_cast<int>(seconds * rate); ++i) a.samples.push_back(0.1f * std::sin(0.05f * i));
  ASSERT_TRUE(io::write_wav(path, a).ok());
}

// A generic-layout folder: 2 utterances of 10 frames at 10 fps, 3 marks in 2-D.
void make_generic(const std::string& dir) {
  for (const char* id : {"a", "b"}) {
    std::string csv = "# comment\nframe,nose_x,nose_y,lip_corner_left_x,lip_corner_left_y,chin_x,chin_y\n";
    for (int f = 0; f < 10; ++f)
      csv += std::to_string(f) + ",0,0," + std::to_string(20 + 0.1 * f) + ",25," + std::to_string(0.05 * f) + "," +
             std::to_string(60 + std::sin(f)) + "\n";
    write_text(dir + "/" + id + ".csv", csv);
    write_tone(dir + "/" + id + ".wav", 1.0);
  }
}

TEST(CorpusIo, GenericImportRoundTrips) {
  TempDir in("csv_in"), out("csv_out");
  make_generic(in.path());
  CsvImportOptions options;
  options.frame_rate_hz = 10;
  options.reference_marks = {"nose"};
  options.head_motion = "translation";
  ImportReport report;
  const Status s = import_csv(in.path(), out / "c", false, options, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.utterances, 2);
  auto info = read_corpus_info(out / "c");
  ASSERT_TRUE(info.ok()) << info.message();
  EXPECT_EQ(info->marks.names, (std::vector<std::string>{"nose", "lip_corner_left", "chin"}));
  EXPECT_EQ(info->head_motion, HeadMotion::kTranslation);
  auto u = read_utterance(out / "c", *info, 1);
  ASSERT_TRUE(u.ok()) << u.message();
  ASSERT_EQ(u->faces.rows(), 10);
  EXPECT_DOUBLE_EQ(u->faces(3, info->marks.column(1, 0)), 20.3);  // lip_corner_left_x, frame 3
  EXPECT_NEAR(u->faces(3, info->marks.column(2, 1)), 60 + std::sin(3.0), 1e-5);  // written with 6 digits
  // Re-parsing what was written gives the same description.
  EXPECT_EQ(format_corpus_json(*parse_corpus_json(format_corpus_json(*info), "x")), format_corpus_json(*info));
}

TEST(CorpusIo, WrongColumnCountIsRejectedAndNothingIsLost) {
  TempDir in("csv_bad"), out("csv_bad_out");
  make_generic(in.path());
  write_text(in / "b.csv", "frame,nose_x,nose_y,lip_corner_left_x,lip_corner_left_y,chin_x,chin_y\n0,0,0,20,25,0\n");
  // An existing output folder must survive a failed --force import untouched.
  std::filesystem::create_directories(out / "c");
  write_text(out / "c/keep.txt", "precious");
  const auto before_in = test::snapshot(in.path()), before_out = test::snapshot(out.path());
  CsvImportOptions options;
  options.frame_rate_hz = 10;
  const Status s = import_csv(in.path(), out / "c", true, options, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("b.csv:2: 6 columns, expected 7"), std::string::npos) << s.message();
  EXPECT_EQ(test::snapshot(in.path()), before_in);
  EXPECT_EQ(test::snapshot(out.path()), before_out);
}

TEST(CorpusIo, WavShorterThanMarksIsRejected) {
  TempDir in("csv_short"), out("csv_short_out");
  make_generic(in.path());
  write_tone(in / "a.wav", 0.5);  // 10 frames at 10 fps need 1 s
  CsvImportOptions options;
  options.frame_rate_hz = 10;
  const Status s = import_csv(in.path(), out / "c", false, options, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("a.wav lasts 0.5"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("within one frame"), std::string::npos) << s.message();
  EXPECT_FALSE(std::filesystem::exists(out / "c"));
  EXPECT_TRUE(std::filesystem::is_empty(out.path())) << "no staging folder left behind";
}

TEST(CorpusIo, ShortWavInsideACorpusFolderIsRejectedOnRead) {
  TempDir in("csv_ok"), out("csv_ok_out");
  make_generic(in.path());
  CsvImportOptions options;
  options.frame_rate_hz = 10;
  ASSERT_TRUE(import_csv(in.path(), out / "c", false, options, nullptr).ok());
  write_tone(out / "c/a.wav", 0.4);
  auto info = read_corpus_info(out / "c");
  ASSERT_TRUE(info.ok());
  auto u = read_utterance(out / "c", *info, 0);
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.message().find("audio and marks must agree within one frame"), std::string::npos) << u.message();
}

TEST(CorpusIo, FolderWithoutCorpusJsonIsNotACorpus) {
  TempDir dir("nojson");
  auto info = read_corpus_info(dir.path());
  ASSERT_FALSE(info.ok());
  EXPECT_NE(info.message().find("is not a corpus folder"), std::string::npos) << info.message();
  EXPECT_NE(info.message().find("corpus.json is missing"), std::string::npos);
  std::string output;
  EXPECT_NE(test::run_cli("corpus info " + dir.path(), &output), 0);
  EXPECT_NE(output.find("corpus.json is missing"), std::string::npos) << output;
}

TEST(CorpusIo, NeutralFrameOutOfRangeIsRejected) {
  TempDir in("csv_nf"), out("csv_nf_out");
  make_generic(in.path());
  CsvImportOptions options;
  options.frame_rate_hz = 10;
  options.neutral = "frame:a:10";  // a has frames 0..9
  const Status s = import_csv(in.path(), out / "c", false, options, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("neutral.frame 10 is out of range: a has 10 frames (0..9)"), std::string::npos)
      << s.message();
  // The same in a hand-edited corpus.json: reading fails, and `avhmm basis` writes nothing.
  options.neutral = "frame:a:9";
  ASSERT_TRUE(import_csv(in.path(), out / "c", false, options, nullptr).ok());
  std::string json = io::read_file(out / "c/corpus.json").value();
  json.replace(json.find("\"frame\": 9"), 10, "\"frame\": 99");
  write_text(out / "c/corpus.json", json);
  write_text(out / "basis.json", "old");
  std::string output;
  EXPECT_NE(test::run_cli("basis " + out / "c" + " -o " + out / "basis.json", &output), 0);
  EXPECT_NE(output.find("neutral.frame 99 is out of range"), std::string::npos) << output;
  EXPECT_EQ(io::read_file(out / "basis.json").value(), "old");
}

TEST(CorpusIo, MarksHeaderMustMatchCorpusJson) {
  MarkLayout layout{{"a", "b"}, 2};
  TempDir dir("marks");
  write_text(dir / "u.marks.csv", "frame,a_x,b_x,a_y\n0,1,2,3\n");
  auto r = read_marks(dir / "u.marks.csv", layout);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("4 columns, expected 5"), std::string::npos) << r.message();
  write_text(dir / "u.marks.csv", "frame,a_x,b_x,b_y,a_y\n0,1,2,3,4\n");
  r = read_marks(dir / "u.marks.csv", layout);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("column 4 is \"b_y\", expected \"a_y\""), std::string::npos) << r.message();
  // NaN rows are missing frames, kept as NaN (never zero).
  Eigen::MatrixXd faces(2, 4);
  faces << 1, 2, 3, 4, std::nan(""), 2, 3, 4;
  ASSERT_TRUE(write_marks(dir / "v.marks.csv", layout, faces).ok());
  auto back = read_marks(dir / "v.marks.csv", layout);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(back->row(1).array().isNaN().all());
  EXPECT_EQ(back->row(0), faces.row(0));
}

TEST(CorpusIo, BasisJsonRoundTrips) {
  VisualBasis b;
  b.marks = MarkLayout{{"nose_tip", "chin", "lip_corner_left"}, 2};
  b.neutral = Eigen::VectorXd::LinSpaced(6, 1, 6);
  b.components = Eigen::MatrixXd::Random(6, 2);
  b.head.motion = HeadMotion::kTranslation;
  b.head.marks = {0};
  b.head.positions = Eigen::MatrixXd::Constant(1, 2, 0.5);
  TempDir dir("basis");
  ASSERT_TRUE(write_basis(dir / "b.json", b, nlohmann::json::object()).ok());
  auto back = read_basis(dir / "b.json");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->marks.names, b.marks.names);
  EXPECT_EQ(back->components, b.components);
  EXPECT_EQ(back->neutral, b.neutral);
  EXPECT_EQ(back->head.positions, b.head.positions);
  write_text(dir / "c.json", "{\"format\": \"avhmm-visual-basis\", \"mark_names\": [\"a\"], \"mark_dim\": 4}");
  auto bad = read_basis(dir / "c.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("mark_dim"), std::string::npos) << bad.message();
  write_text(dir / "d.json", "{not json");
  EXPECT_FALSE(read_basis(dir / "d.json").ok());
}

}  // namespace
}  // namespace avhmm::corpus
