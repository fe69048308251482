// `avhmm corpus import session`: a made-up take written as the page saves it
// (docs/session-format.md: session.json, float WAV, frames.csv, vertices.f32) and imported.
// The vertices move linearly in time, so the 25 fps marks are known in closed form (linear
// interpolation reproduces a line); the audio is loud but for one stretch, whose frames
// must be the neutral ones; a stretch without a face leaves one sentence out and puts
// missing frames in another; the last kept sentence is the held-out one. Errors name the file
// and field (missing file, another version, wrong sizes, frames out of order) and write nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/import_session.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/training/face_mesh_marks.h"
#include "avhmm/training/ibug68_layout.h"
#include "corpus/corpus_test_support.h"

namespace avhmm::corpus {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

constexpr double kRate = 16000;
constexpr std::int64_t kStartFrame = 160000;  // the clock's sample frame of the first sample: 10 s
constexpr int kFrames = 100;                  // ~25 fps with jitter over 4 s
constexpr int kNoFaceFrom = 62, kNoFaceTo = 85;

double frame_time(int f) { return 10.0 + f * 0.04 + 0.004 * std::sin(f); }
// Vertex k of a face at time t (pixels).
double vertex_x(int k, double t) { return 300 + 0.5 * k + 20 * t; }
double vertex_y(int k, double t) { return 200 + 0.3 * k - 10 * t; }
// Loud everywhere but [10.5, 10.8) s, a stretch of s01.
float sample(std::int64_t i) {
  const double t = (kStartFrame + i) / kRate;
  const double amplitude = (t >= 10.5 && t < 10.8) ? 1e-4 : 0.3;
  return static_cast<float>(amplitude * std::sin(2 * M_PI * 220 * t + 0.3 * std::sin(7.0 * i)));
}

std::string le32(std::uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}
std::string le16(std::uint16_t v) { return le32(v).substr(0, 2); }

std::string float_wav(const std::vector<float>& samples) {
  std::string data;
  for (float x : samples) {
    std::uint32_t u;
    std::memcpy(&u, &x, 4);
    data += le32(u);
  }
  return "RIFF" + le32(50 + data.size()) + "WAVE" + "fmt " + le32(18) + le16(3) + le16(1) + le32(16000) + le32(64000) +
         le16(4) + le16(32) + le16(0) + "fact" + le32(4) + le32(samples.size()) + "data" + le32(data.size()) + data;
}

struct Sentence {
  const char* id;
  double start, end;
};
const Sentence kSentences[] = {{"s01", 10.1, 11.3}, {"s02", 11.3, 12.52}, {"s03", 12.52, 13.9}, {"s04", 13.9, 13.95}};

// wall_rate > 0: each press also on a wall clock running wall_rate times as fast as the audio
// clock, and the drift judged from 1 s of take on (the test's take is 3.85 s long).
std::string manifest(int version = 1, int frames = kFrames, int samples = 64000, double wall_rate = 0) {
  std::ostringstream j;
  j.precision(17);
  j << "{\"format\": \"avhmm-session\", \"version\": " << version << ", \"name\": \"me\", \"created\": \"2026-12-22T14:00:00Z\",\n"
    << "\"audio\": {\"file\": \"audio.wav\", \"sample_rate_hz\": 16000, \"start_frame\": " << kStartFrame
    << ", \"samples\": " << samples << "},\n"
    << "\"frames\": {\"file\": \"frames.csv\", \"count\": " << frames << "},\n"
    << "\"vertices\": {\"file\": \"vertices.f32\", \"encoding\": \"float32le\", \"shape\": [" << frames << ", 468, 3]},\n"
    << "\"sentences\": [";
  for (size_t s = 0; s < std::size(kSentences); ++s)
    j << (s ? ", " : "") << "{\"id\": \"" << kSentences[s].id << "\", \"text\": \"Sentence " << s + 1
      << ".\", \"start_s\": " << kSentences[s].start << ", \"end_s\": " << kSentences[s].end
      << (wall_rate > 0 ? ", \"wall_start_s\": " + std::to_string(500 + (kSentences[s].start - 10.1) * wall_rate) +
                              ", \"wall_end_s\": " + std::to_string(500 + (kSentences[s].end - 10.1) * wall_rate)
                        : std::string())
      << "}";
  j << "],\n\"options\": {\"frame_rate_hz\": 25, \"max_gap_s\": 0.25, \"min_face_fraction\": 0.5, \"neutral_frames\": 6, "
       "\"held_out_fraction\": 0.2, \"min_seconds\": 30, \"min_utterances\": 5"
    << (wall_rate > 0 ? ", \"max_clock_drift\": 0.15, \"min_drift_span_s\": 1" : "") << "}}\n";
  return j.str();
}

void write_session(const std::string& dir) {
  std::vector<float> audio(64000);
  for (size_t i = 0; i < audio.size(); ++i) audio[i] = sample(static_cast<std::int64_t>(i));
  std::ostringstream csv;
  csv.precision(17);
  csv << "frame,time_s,face\n";
  std::string vertices;
  for (int f = 0; f < kFrames; ++f) {
    const bool face = f < kNoFaceFrom || f > kNoFaceTo;
    csv << f << "," << frame_time(f) << "," << (face ? 1 : 0) << "\n";
    for (int k = 0; k < kFaceMeshVertices; ++k) {
      const float v[3] = {face ? static_cast<float>(vertex_x(k, frame_time(f))) : NAN,
                          face ? static_cast<float>(vertex_y(k, frame_time(f))) : NAN, face ? -1.0f * k : NAN};
      for (float x : v) {
        std::uint32_t u;
        std::memcpy(&u, &x, 4);
        vertices += le32(u);
      }
    }
  }
  ASSERT_TRUE(io::write_file_atomic(dir + "/session.json", manifest()).ok());
  ASSERT_TRUE(io::write_file_atomic(dir + "/audio.wav", float_wav(audio)).ok());
  ASSERT_TRUE(io::write_file_atomic(dir + "/frames.csv", csv.str()).ok());
  ASSERT_TRUE(io::write_file_atomic(dir + "/vertices.f32", vertices).ok());
}

TEST(SessionImport, BuildsThePagesCorpus) {
  TempDir tmp("session");
  const std::string session = tmp / "me-session", out = tmp / "corpus", held = tmp / "held";
  fs::create_directories(session);
  write_session(session);
  ImportReport report;
  SessionImportOptions options;
  options.held_out_dir = held;
  const Status s = import_session(session, out, false, options, &report);
  ASSERT_TRUE(s.ok()) << s.message();

  // s03 has a face in under half its frames, s04 is under two frames long: left out. Of s01
  // and s02, the last is held out.
  std::string notes;
  for (const auto& n : report.notes) notes += n + "\n";
  EXPECT_NE(notes.find("left out (a face in too few frames, or under 2 frames long): s03, s04"), std::string::npos) << notes;
  EXPECT_NE(notes.find("held out"), std::string::npos) << notes;
  EXPECT_NE(notes.find("warning:"), std::string::npos) << notes;  // far below the page's 30 s
  const CorpusInfo info = read_corpus_info(out).value();
  ASSERT_EQ(info.utterances.size(), 1u);
  EXPECT_EQ(info.utterances[0].id, "s01");
  EXPECT_EQ(info.utterances[0].text, "Sentence 1.");
  EXPECT_EQ(info.name, "me");
  EXPECT_EQ(info.frame_rate_hz, 25);
  EXPECT_EQ(info.head_motion, HeadMotion::kSimilarity);
  EXPECT_EQ(info.neutral.method, NeutralMethod::kUtteranceFrames);
  const CorpusInfo held_info = read_corpus_info(held).value();
  ASSERT_EQ(held_info.utterances.size(), 1u);
  EXPECT_EQ(held_info.utterances[0].id, "s02");

  // s01: floor(1.2 · 25) = 30 frames at 10.1 + k/25 s, every mark on its vertex's line.
  const Utterance u = read_utterance(out, info, 0).value();
  ASSERT_EQ(u.faces.rows(), 30);
  EXPECT_TRUE(missing_frames(u.faces).empty());
  for (int k = 0; k < 30; ++k) {
    const double t = 10.1 + k / 25.0;
    for (int m = 0; m < kIbug68MarkCount; ++m) {
      const int v = face_mesh_vertex_for_ibug(kIbug68Marks[m].ibug_index);
      ASSERT_NEAR(u.faces(k, info.marks.column(m, 0)), vertex_x(v, t), 2e-4) << "frame " << k << " mark " << m;
      ASSERT_NEAR(u.faces(k, info.marks.column(m, 1)), vertex_y(v, t), 2e-4) << "frame " << k << " mark " << m;
    }
  }
  // Its audio: the clock's samples round(10.1 · 16000) … (16-bit in the corpus).
  ASSERT_EQ(u.audio.samples.size(), 19200u);
  for (size_t i = 0; i < u.audio.samples.size(); ++i)
    ASSERT_NEAR(u.audio.samples[i], sample(161600 - kStartFrame + static_cast<std::int64_t>(i)), 1.0 / 32767) << i;
  // The neutral face: the 6 quietest frames, inside the quiet stretch 10.5-10.8 s (frames 10-17).
  ASSERT_EQ(info.utterances[0].neutral_frames.size(), 6u);
  for (int f : info.utterances[0].neutral_frames) EXPECT_TRUE(f >= 10 && f <= 17) << f;

  // s02 (11.3-12.52 s, floor(30.5) = 30 frames) ends where the face goes: its last frame
  // (12.46 s) lies between frame 61 (12.436 s, a face) and frame 62 (none), so it is missing.
  const Utterance h = read_utterance(held, held_info, 0).value();
  EXPECT_EQ(h.faces.rows(), 30);
  EXPECT_EQ(missing_frames(h.faces), std::vector<int>{29});
}

// A take whose audio clock fell behind the wall clock is put on the camera's clock, and the
// CLI says by how much; beyond what the page corrects (the session's max_clock_drift) the page
// refuses it, and the CLI imports it with a warning that says so.
TEST(SessionImport, WarnsOfATakeWhoseAudioClockDrifted) {
  TempDir tmp("session_drift");
  const std::string session = tmp / "s";
  fs::create_directories(session);
  write_session(session);
  auto notes_for = [&](double wall_rate, const std::string& out) {
    EXPECT_TRUE(io::write_file_atomic(session + "/session.json", manifest(1, kFrames, 64000, wall_rate)).ok());
    ImportReport report;
    const Status s = import_session(session, tmp / out, false, SessionImportOptions(), &report);
    EXPECT_TRUE(s.ok()) << s.message();
    std::string notes;
    for (const auto& n : report.notes) notes += n + "\n";
    return notes;
  };
  // 10 % slow: corrected, and said so.
  const std::string slow = notes_for(1 / 0.9, "slow");
  EXPECT_NE(slow.find("clock drift: the take's audio clock ran 10.00 % slower than the camera's; the audio was put on the "
                      "camera's clock (1 linear piece, moved by up to 0.428 s)"),
            std::string::npos) << slow;  // 3.85 s of take on the audio clock, 3.85 / 0.9 s on the wall clock
  EXPECT_EQ(slow.find("warning: the take's audio clock"), std::string::npos) << slow;
  // 20 % slow: beyond the session's 15 %: also the warning.
  const std::string starved = notes_for(1 / 0.8, "starved");
  EXPECT_NE(starved.find("warning: the take's audio clock ran 20.0 % slower than the page's wall clock, more than the 15 %"),
            std::string::npos) << starved;
  // In step (to the microsecond the manifest's wall times are written to): nothing to say.
  const std::string in_sync = notes_for(1, "in_sync");
  EXPECT_EQ(in_sync.find("clock"), std::string::npos) << in_sync;
}

// Found by tests/fuzz/session_zip_fuzz.cc: a central-directory entry whose local-header
// offset is near 2^32 wrapped the bounds check around (offset + 30 in 32 bits) and the reader
// read 4 GB past the zip. It is refused as damaged.
TEST(SessionImport, AZipWhoseLocalHeaderOffsetWrapsAroundIsRefused) {
  auto le = [](std::uint32_t v, int bytes) {
    std::string out;
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
    return out;
  };
  const std::string name = "session.json";
  const std::string entry = le(0x02014B50u, 4) + le(20, 2) + le(20, 2) + le(0, 2) + le(0, 2) + le(0, 4) + le(0, 4) +
                            le(0, 4) + le(0, 4) + le(static_cast<std::uint32_t>(name.size()), 2) + le(0, 2) + le(0, 2) +
                            le(0, 2) + le(0, 2) + le(0, 4) + le(0xFFFFFFF0u, 4) + name;
  const std::string zip = entry + le(0x06054B50u, 4) + le(0, 2) + le(0, 2) + le(1, 2) + le(1, 2) +
                          le(static_cast<std::uint32_t>(entry.size()), 4) + le(0, 4) + le(0, 2);
  auto session = read_session_zip(zip, "wrap.zip");
  ASSERT_FALSE(session.ok());
  EXPECT_NE(session.message().find("wrap.zip: not a session zip (session.json: damaged local header)"), std::string::npos)
      << session.message();
}

TEST(SessionImport, TheCliWritesTheCorpusAndReportsIt) {
  TempDir tmp("session_cli");
  const std::string session = tmp / "s";
  fs::create_directories(session);
  write_session(session);
  std::string output;
  ASSERT_EQ(test::run_cli("corpus import session '" + session + "' -o '" + (tmp / "c") + "' --all", &output), 0) << output;
  EXPECT_NE(output.find("wrote"), std::string::npos) << output;
  EXPECT_EQ(read_corpus_info(tmp / "c").value().utterances.size(), 2u);  // --all: s01 and s02
  ASSERT_EQ(test::run_cli("corpus info '" + (tmp / "c") + "'", &output), 0) << output;
}

// Every failure names the file or field and leaves no output.
TEST(SessionImport, RefusesBrokenSessionsNamingTheProblem) {
  struct Case {
    const char* what;
    std::function<void(const std::string&)> breaks;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"missing vertices", [](const std::string& d) { fs::remove(d + "/vertices.f32"); }, "vertices.f32 is missing"},
      {"newer version", [](const std::string& d) { (void)io::write_file_atomic(d + "/session.json", manifest(2)); },
       "version 2 is not supported"},
      {"frame count", [](const std::string& d) { (void)io::write_file_atomic(d + "/session.json", manifest(1, kFrames + 1)); },
       "frames.csv: 100 frames, but"},
      {"sample count", [](const std::string& d) { (void)io::write_file_atomic(d + "/session.json", manifest(1, kFrames, 64001)); },
       "audio.wav: 64000 samples, but"},
      {"vertex bytes",
       [](const std::string& d) {
         std::string v = io::read_file(d + "/vertices.f32").value();
         (void)io::write_file_atomic(d + "/vertices.f32", v.substr(0, v.size() - 4));
       },
       "bytes, expected 100 frames"},
      {"frame order",
       [](const std::string& d) {
         std::string c = io::read_file(d + "/frames.csv").value();
         c.replace(c.find("\n3,"), 3, "\n4,");
         (void)io::write_file_atomic(d + "/frames.csv", c);
       },
       "row 3 has frame 4"},
      {"not a session", [](const std::string& d) { fs::remove(d + "/session.json"); }, "session.json is missing"},
  };
  for (const Case& c : cases) {
    TempDir tmp("session_bad");
    const std::string session = tmp / "s", out = tmp / "c";
    fs::create_directories(session);
    write_session(session);
    c.breaks(session);
    const Status s = import_session(session, out, false, {}, nullptr);
    ASSERT_FALSE(s.ok()) << c.what;
    EXPECT_NE(s.message().find(c.message), std::string::npos) << c.what << ": " << s.message();
    EXPECT_FALSE(fs::exists(out)) << c.what;
  }
  // No face anywhere: the page's "no face" case, refused.
  TempDir tmp("session_noface");
  const std::string session = tmp / "s";
  fs::create_directories(session);
  write_session(session);
  std::string csv = io::read_file(session + "/frames.csv").value();
  for (size_t at = 0; (at = csv.find(",1\n", at)) != std::string::npos;) csv.replace(at, 3, ",0\n");
  ASSERT_TRUE(io::write_file_atomic(session + "/frames.csv", csv).ok());
  const Status s = import_session(session, tmp / "c", false, {}, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no face was found in the recording"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace avhmm::corpus
