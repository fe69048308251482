// `avhmm corpus import video --landmarks mesh`: the mesh CSV → marks mapping on a made-up
// CSV (each mark gets its own vertex's x, y; rows without a face are missing; bad files are
// refused naming the problem), and the whole import on three GRID s1 videos (needs
// ../shared/data/grid_s1/video, node and Chromium; skipped otherwise): the corpus has the
// layout of `corpus import grid` (same marks, references, feature points, head motion, frame
// rate and frames per utterance), its audio is GRID's 16 kHz wav (within 1 LSB: the same
// ffmpeg conversion), its inner-lip opening follows the face-api landmarks (r >= 0.9 per
// clip), no face is found in the frames face-api found none in (lgbf8n's broken frames 0-11),
// the neutral face is those of the first and last three frames with a face, and `corpus info` and
// `train` accept it. Videos whose frame times wander (frames dropped, a phone's jittered
// clock) are resampled onto a constant grid without flags, and a 29.97 fps one is kept as it
// is, each saying so in one line. Errors: a file that is not a video, a video with no face
// (which frames), a missing tracker; nothing is written then.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/import_video_mesh.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/training/face_mesh_marks.h"
#include "corpus/corpus_test_support.h"
#include "test_support.h"

namespace avhmm::corpus {
namespace {

constexpr int kVertices = 468;

// A mesh_landmarks.mjs CSV: vertex k at (1000 + k + f, 2000 + k - f) in frame f; frame
// `no_face` without a face.
std::string made_up_csv(int frames, int no_face) {
  std::ostringstream out;
  out << "# mesh_landmarks width=360 height=288 fps=25 vertices=468 video=x.mp4\n# about the columns\nframe,face";
  for (int k = 0; k < kVertices; ++k) out << ",x" << k << ",y" << k << ",z" << k;
  out << "\n";
  for (int f = 0; f < frames; ++f) {
    out << f << "," << (f == no_face ? 0 : 1);
    for (int k = 0; k < kVertices; ++k) {
      if (f == no_face)
        out << ",nan,nan,nan";
      else
        out << "," << 1000 + k + f << "," << 2000 + k - f << "," << -k;
    }
    out << "\n";
  }
  return out.str();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(MeshTrack, EachMarkTakesItsVertexAndFacelessFramesAreMissing) {
  test::TempDir dir("mesh_csv");
  write_text(dir / "a.mesh.csv", made_up_csv(4, 2));
  auto track = read_mesh_track(dir / "a.mesh.csv");
  ASSERT_TRUE(track.ok()) << track.message();
  EXPECT_EQ(track->frame_rate_hz, 25);
  EXPECT_EQ(track->width, 360);
  EXPECT_EQ(track->height, 288);
  CorpusInfo layout;
  std::vector<int> ibug;
  set_ibug68_layout(&layout, &ibug);
  ASSERT_EQ(track->faces.rows(), 4);
  ASSERT_EQ(track->faces.cols(), layout.marks.face_size());
  EXPECT_EQ(missing_frames(track->faces), std::vector<int>{2});
  // The inner-lip midpoints are the mesh's 13 and 14 (feature points 2.2 and 2.3).
  EXPECT_EQ(face_mesh_vertex_for_ibug(62), 13);
  EXPECT_EQ(face_mesh_vertex_for_ibug(66), 14);
  EXPECT_EQ(face_mesh_vertex_for_ibug(8), 152);
  EXPECT_EQ(face_mesh_vertex_for_ibug(0), -1);  // the jaw line is not a mark
  for (int m = 0; m < layout.marks.num_marks(); ++m) {
    const int vertex = face_mesh_vertex_for_ibug(ibug[m]);
    ASSERT_GE(vertex, 0) << layout.marks.names[m];
    for (int f : {0, 3}) {
      EXPECT_EQ(track->faces(f, layout.marks.column(m, 0)), 1000 + vertex + f) << layout.marks.names[m];
      EXPECT_EQ(track->faces(f, layout.marks.column(m, 1)), 2000 + vertex - f) << layout.marks.names[m];
    }
  }
}

// The tracker's t_s column (each frame's time from the first): read as written; a CSV
// without it (written before it was) has its frames at f / fps; times must increase.
std::string with_times(const std::string& csv, const std::vector<std::string>& times) {
  std::istringstream in(csv);
  std::string line, out;
  int row = -1;
  while (std::getline(in, line)) {
    if (line[0] != '#') {
      const size_t comma = line.find(',');
      line.insert(comma + 1, (row < 0 ? std::string("t_s") : times.at(static_cast<size_t>(row))) + ",");
      ++row;
    }
    out += line + "\n";
  }
  return out;
}

TEST(MeshTrack, FrameTimesAreReadFromTheTimeColumn) {
  test::TempDir dir("mesh_times");
  write_text(dir / "old.csv", made_up_csv(3, -1));
  EXPECT_EQ(read_mesh_track(dir / "old.csv").value().times_s, (std::vector<double>{0, 0.04, 0.08}));
  write_text(dir / "timed.csv", with_times(made_up_csv(3, -1), {"0", "0.033", "0.1"}));
  auto timed = read_mesh_track(dir / "timed.csv");
  ASSERT_TRUE(timed.ok()) << timed.message();
  EXPECT_EQ(timed->times_s, (std::vector<double>{0, 0.033, 0.1}));
  EXPECT_EQ(timed->faces.rows(), 3);
  write_text(dir / "back.csv", with_times(made_up_csv(3, -1), {"0", "0.05", "0.05"}));
  EXPECT_NE(read_mesh_track(dir / "back.csv").message().find("frame 2 has time 0.05"), std::string::npos);
}

TEST(MeshTrack, RefusesFilesItDidNotWrite) {
  test::TempDir dir("mesh_bad");
  write_text(dir / "no_comment.csv", made_up_csv(2, -1).substr(made_up_csv(2, -1).find('\n') + 1));
  auto a = read_mesh_track(dir / "no_comment.csv");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find("# mesh_landmarks width=W height=H fps=R"), std::string::npos) << a.message();
  std::string text = made_up_csv(3, -1);
  const size_t row1 = text.find("\n1,");
  text.replace(row1, 3, "\n7,");
  write_text(dir / "frames.csv", text);
  auto b = read_mesh_track(dir / "frames.csv");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("row 1 has frame 7"), std::string::npos) << b.message();
  write_text(dir / "short.csv", "# mesh_landmarks width=360 height=288 fps=25\nframe,face,x0,y0,z0\n0,1,1,2,3\n");
  auto c = read_mesh_track(dir / "short.csv");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("expected frame,t_s,face,x0,y0,z0..x467,y467,z467"), std::string::npos) << c.message();
}

bool have_browser() {
  return std::system("command -v node >/dev/null 2>&1") == 0 && std::filesystem::exists("/usr/bin/chromium") &&
         std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
}

double opening_r(const Utterance& a, const Utterance& b, const MarkLayout& marks) {
  const int upper = marks.find("upper_lip_inner_mid"), lower = marks.find("lower_lip_inner_mid");
  std::vector<double> x, y;
  for (Eigen::Index f = 0; f < a.faces.rows(); ++f) {
    auto opening = [&](const Eigen::MatrixXd& faces) {
      return std::hypot(faces(f, marks.column(lower, 0)) - faces(f, marks.column(upper, 0)),
                        faces(f, marks.column(lower, 1)) - faces(f, marks.column(upper, 1)));
    };
    const double oa = opening(a.faces), ob = opening(b.faces);
    if (std::isfinite(oa) && std::isfinite(ob)) {
      x.push_back(oa);
      y.push_back(ob);
    }
  }
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

TEST(MeshVideoImport, GridVideosGiveTheGridLayoutAndTrain) {
  AVHMM_REQUIRE_SHARED("data/grid_s1/video/bbaf2n.mpg");
  if (!have_browser()) GTEST_SKIP() << "needs node, ffmpeg and /usr/bin/chromium";
  const std::string grid = test::shared_dir() + "/data/grid_s1";
  const std::vector<std::string> ids = {"bbaf2n", "lbiq1s", "lgbf8n"};
  test::TempDir out("mesh_import");
  std::string videos;
  for (const std::string& id : ids) videos += " '" + grid + "/video/" + id + ".mpg'";
  const test::CliRun run = test::run_cli("corpus import video --landmarks mesh" + videos + " -o '" + (out / "mesh") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("wrote " + (out / "mesh") + ": 3 utterances, 225 frames"), std::string::npos) << run.output;

  GridImportOptions grid_options;
  grid_options.ids = ids;
  ASSERT_TRUE(import_grid(grid, out / "grid", false, grid_options, nullptr).ok());
  auto mesh = read_corpus_info(out / "mesh");
  auto face_api = read_corpus_info(out / "grid");
  ASSERT_TRUE(mesh.ok()) << mesh.message();
  ASSERT_TRUE(face_api.ok()) << face_api.message();
  EXPECT_EQ(mesh->marks.names, face_api->marks.names);
  EXPECT_EQ(mesh->marks.dim, face_api->marks.dim);
  EXPECT_EQ(mesh->reference_marks, face_api->reference_marks);
  EXPECT_EQ(mesh->feature_points, face_api->feature_points);
  EXPECT_EQ(mesh->head_motion, face_api->head_motion);
  EXPECT_EQ(mesh->units, face_api->units);
  EXPECT_EQ(mesh->frame_rate_hz, face_api->frame_rate_hz);
  ASSERT_EQ(mesh->utterances.size(), ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(mesh->utterances[i].id, ids[i]);
    auto a = read_utterance(out / "mesh", *mesh, static_cast<int>(i));
    auto b = read_utterance(out / "grid", *face_api, face_api->find_utterance(ids[i]));
    ASSERT_TRUE(a.ok()) << a.message();
    ASSERT_TRUE(b.ok()) << b.message();
    EXPECT_EQ(a->faces.rows(), b->faces.rows()) << ids[i];
    // No face in the same frames as face-api: lgbf8n's broken grey frames 0-11.
    EXPECT_EQ(missing_frames(a->faces), missing_frames(b->faces)) << ids[i];
    // Neutral face: those of the first and last three frames with a face.
    const std::vector<int> neutral = ids[i] == "lgbf8n" ? std::vector<int>{72, 73, 74}
                                                        : std::vector<int>{0, 1, 2, 72, 73, 74};
    EXPECT_EQ(a->info->neutral_frames, neutral) << ids[i];
    ASSERT_EQ(a->audio.sample_rate_hz, 16000);
    ASSERT_EQ(a->audio.samples.size(), b->audio.samples.size()) << ids[i];
    float worst = 0;
    for (size_t k = 0; k < a->audio.samples.size(); ++k) worst = std::max(worst, std::abs(a->audio.samples[k] - b->audio.samples[k]));
    EXPECT_LE(worst, 1.5f / 32768) << ids[i];
    const double r = opening_r(*a, *b, mesh->marks);
    EXPECT_GE(r, 0.9) << ids[i] << ": inner-lip opening r against face-api";
    std::cerr << ids[i] << ": inner-lip opening r " << r << "\n";
  }
  const test::CliRun info = test::run_cli("corpus info '" + (out / "mesh") + "'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("utterances 3"), std::string::npos) << info.output;
  const test::CliRun train = test::run_cli("train '" + (out / "mesh") + "' -o '" + (out / "m.json") +
                                           "' --states 2 --mixtures 1 --components 2 --iterations 2 --quiet");
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const test::CliRun eval = test::run_cli("eval '" + (out / "m.json") + "' '" + (out / "grid") + "' --opening");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
}

// The three kinds of real-world timing, made from a GRID clip with Debian's ffmpeg.
TEST(MeshVideoImport, VariableFrameRatesAreResampledWithoutFlags) {
  AVHMM_REQUIRE_SHARED("data/grid_s1/video/bbaf2n.mpg");
  if (!have_browser()) GTEST_SKIP() << "needs node, ffmpeg and /usr/bin/chromium";
  const std::string grid = test::shared_dir() + "/data/grid_s1";
  const std::string clip = grid + "/video/bbaf2n.mpg";
  test::TempDir dir("mesh_vfr");
  const std::string encode = " -c:v libx264 -preset ultrafast -pix_fmt yuv420p -c:a aac ";
  // Frames 60-63 (of 75 at 25 fps) dropped, the others keeping their times.
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -i '" + clip + "' -vf \"select='not(between(n,60,63))'\" -fps_mode vfr" +
                         encode + "'" + (dir / "missing.mp4") + "'").c_str()), 0);
  // NTSC's 29.97 fps, constant.
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -i '" + clip + "' -r 30000/1001" + encode + "'" + (dir / "ntsc.mp4") + "'").c_str()), 0);
  // A phone's: ~30 fps with each frame up to 7 ms early or late, in a 90 kHz time base (its
  // nominal rate 90000/1, as phones write).
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -i '" + clip + "' -vf \"fps=30,settb=1/90000,setpts='(N/30+0.007*sin(N*2.3))/TB'\"" +
                         " -fps_mode vfr -enc_time_base 1/90000 -video_track_timescale 90000" + encode + "'" + (dir / "phone.mp4") + "'")
                            .c_str()), 0);
  GridImportOptions grid_options;
  grid_options.ids = {"bbaf2n"};
  ASSERT_TRUE(import_grid(grid, dir / "grid", false, grid_options, nullptr).ok());
  const CorpusInfo face_api_info = read_corpus_info(dir / "grid").value();
  const Utterance face_api = read_utterance(dir / "grid", face_api_info, 0).value();

  auto import = [&](const std::string& name) {
    const test::CliRun run = test::run_cli("corpus import video --landmarks mesh '" + (dir / (name + ".mp4")) + "' -o '" + (dir / name) + "'");
    EXPECT_EQ(run.exit_code, 0) << run.output;
    for (size_t at = run.output.find("  " + name + ": "); at != std::string::npos; at = std::string::npos)
      std::printf("%s\n", run.output.substr(at + 2, run.output.find('\n', at) - at - 2).c_str());  // the timing line
    return run.output;
  };
  const std::string missing = import("missing");
  EXPECT_NE(missing.find("missing: variable frame rate (71 frames over 2.960 s"), std::string::npos) << missing;
  EXPECT_NE(missing.find("resampled to 25 fps, its average (75 frames); 4 frame(s) in gaps are missing: 60-63"), std::string::npos)
      << missing;
  const CorpusInfo missing_info = read_corpus_info(dir / "missing").value();
  EXPECT_EQ(missing_info.frame_rate_hz, 25);
  const Utterance m = read_utterance(dir / "missing", missing_info, 0).value();
  ASSERT_EQ(m.faces.rows(), 75);
  for (int f = 60; f <= 63; ++f) EXPECT_FALSE(m.faces.row(f).allFinite()) << f;
  // The frames kept are where they were: the lips follow face-api's on the original clip
  // (0.9 on the original video; x264's ultrafast re-encoding costs a little).
  EXPECT_GE(opening_r(m, face_api, missing_info.marks), 0.85);

  const std::string ntsc = import("ntsc");
  EXPECT_NE(ntsc.find("ntsc: 90 frames at a constant 29.97 fps: not resampled"), std::string::npos) << ntsc;
  EXPECT_NEAR(read_corpus_info(dir / "ntsc").value().frame_rate_hz, 30000.0 / 1001, 1e-6);

  const std::string phone = import("phone");
  EXPECT_NE(phone.find("phone: variable frame rate (90 frames over"), std::string::npos) << phone;
  EXPECT_NE(phone.find("off a constant"), std::string::npos) << phone;
  EXPECT_EQ(phone.find("in gaps"), std::string::npos) << phone;  // jitter, no frame missing
  const CorpusInfo phone_info = read_corpus_info(dir / "phone").value();
  EXPECT_NEAR(phone_info.frame_rate_hz, 30, 0.1);
  const Utterance p = read_utterance(dir / "phone", phone_info, 0).value();
  EXPECT_NEAR(static_cast<double>(p.faces.rows()), 90, 1);
  EXPECT_TRUE(missing_frames(p.faces).empty());
}

TEST(MeshVideoImport, ErrorsNameTheVideoAndTheProblem) {
  if (!have_browser()) GTEST_SKIP() << "needs node, ffmpeg and /usr/bin/chromium";
  test::TempDir dir("mesh_errors");
  write_text(dir / "text.mp4", "not a video\n");
  const test::CliRun bogus = test::run_cli("corpus import video --landmarks mesh '" + (dir / "text.mp4") + "' -o '" + (dir / "c") + "'");
  EXPECT_NE(bogus.exit_code, 0);
  EXPECT_NE(bogus.output.find("text.mp4: not a video ffmpeg can decode"), std::string::npos) << bogus.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "c"));
  // One second of a test pattern with a tone: decodes, has sound, shows no face.
  const std::string faceless = dir / "pattern.mp4";
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -f lavfi -i testsrc=size=160x120:rate=25:duration=1 -f lavfi -i "
                         "sine=frequency=440:duration=1 -shortest -pix_fmt yuv420p '" + faceless + "'").c_str()), 0);
  const test::CliRun no_face = test::run_cli("corpus import video --landmarks mesh '" + faceless + "' -o '" + (dir / "c") + "'");
  EXPECT_NE(no_face.exit_code, 0);
  EXPECT_NE(no_face.output.find("pattern.mp4: no face found in 25 of 25 frames (100%"), std::string::npos) << no_face.output;
  EXPECT_NE(no_face.output.find("frames 0-24"), std::string::npos) << no_face.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "c"));
  // Variable frame rate is no longer refused: frames 25-49 twice as far apart are resampled
  // (and every other frame there is missing); this one then fails for its lack of a face.
  const std::string vfr = dir / "vfr.mkv";
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -f lavfi -i testsrc=size=160x120:rate=25:duration=2 -f lavfi -i "
                         "sine=frequency=440:duration=3 -vf \"setpts='if(lt(N,25),N,25+2*(N-25))/25/TB'\" -fps_mode vfr "
                         "-shortest -pix_fmt yuv420p '" + vfr + "'").c_str()), 0);
  const test::CliRun variable = test::run_cli("corpus import video --landmarks mesh '" + vfr + "' -o '" + (dir / "c") + "'");
  EXPECT_NE(variable.exit_code, 0);
  EXPECT_NE(variable.output.find("vfr.mkv: no face found in"), std::string::npos) << variable.output;
  // A tracker that is not there (AVHMM_MESH_TRACKER overrides the checkout's).
  setenv("AVHMM_MESH_TRACKER", (dir / "missing.mjs").c_str(), 1);
  const test::CliRun no_tracker = test::run_cli("corpus import video --landmarks mesh '" + faceless + "' -o '" + (dir / "c") + "'");
  unsetenv("AVHMM_MESH_TRACKER");
  EXPECT_NE(no_tracker.exit_code, 0);
  EXPECT_NE(no_tracker.output.find("missing.mjs is missing"), std::string::npos) << no_tracker.output;
}

}  // namespace
}  // namespace avhmm::corpus
