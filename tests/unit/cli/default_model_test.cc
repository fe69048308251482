// The shipped models (default: file mode; live: microphone mode): they load,
// tools/make_model.sh rebuilds them from the GRID data in ../shared (a clean clone
// reproduces models/default.* and models/live.*): byte for byte on the platform that
// made it, and to rounding (1e-9 of each array's largest value) where libm or the CPU's
// code paths round the last bits differently; and it follows real voices: held-out GRID
// utterances and the EMA voices it never heard, better than the level meter; the live model
// within the accuracy bounds of issue "Live mode" at no more than 100 ms of latency.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "cli_runner.h"
#include "test_support.h"

namespace avhmm {
namespace {

int run_make_model(const std::string& out, const std::string& work) {
  const std::string command = "GRID=" + test::shared_dir() + "/data/grid_s1 CLI=" + AVHMM_CLI_PATH + " OUT=" + out +
                              " OUT_LIVE=" + std::filesystem::path(out).parent_path().string() + "/live.json" +
                              " WORK=" + work + " " + AVHMM_SOURCE_DIR + "/tools/make_model.sh > " + work + ".log 2>&1";
  return std::system(command.c_str());
}

TEST(DefaultModel, LoadsAndDescribesItself) {
  const auto info = test::run_cli(std::string("info ") + AVHMM_SOURCE_DIR + "/models/default.json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("N=8 states, M=2 mixtures, full covariance"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("context tc=3"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("adaptive (time constant 2 s"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find(", feature mapping of 256 components"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("FAPs:"), std::string::npos) << info.output;
  // The attribution the GRID licence (CC BY 4.0) asks for travels with the model.
  EXPECT_NE(info.output.find("notice:     Trained on the GRID audio-visual corpus"), std::string::npos) << info.output;
}

// What differs between two models beyond rounding, "" when nothing does: the JSON documents
// (numbers to 1e-12 relative) and every blob array to 1e-9 of its largest magnitude.
std::string model_differences(const std::string& built, const std::string& shipped, double* largest_array_diff) {
  using Json = nlohmann::json;
  const Json a = Json::parse(test::read_file_bytes(built + ".json"), nullptr, false);
  const Json b = Json::parse(test::read_file_bytes(shipped + ".json"), nullptr, false);
  if (a.is_discarded() || b.is_discarded()) return "a model's JSON does not parse";
  const std::string blob_a = test::read_file_bytes(built + ".bin"), blob_b = test::read_file_bytes(shipped + ".bin");
  if (blob_a.size() != blob_b.size()) return "the blobs have different sizes";
  std::string out;
  *largest_array_diff = 0;
  std::function<void(const Json&, const Json&, const std::string&)> walk = [&](const Json& x, const Json& y,
                                                                              const std::string& path) {
    if (x.type() != y.type() && !(x.is_number() && y.is_number())) {
      out += path + ": different types\n";
    } else if (x.is_object() && x.contains("offset") && x.contains("byte_length") && x.size() == 3) {
      if (x != y) {
        out += path + ": different array layout\n";
        return;
      }
      const size_t offset = x["offset"], count = x["byte_length"].get<size_t>() / 8;
      std::vector<double> u(count), v(count);
      std::memcpy(u.data(), blob_a.data() + offset, 8 * count);
      std::memcpy(v.data(), blob_b.data() + offset, 8 * count);
      double scale = 0, diff = 0;
      for (size_t i = 0; i < count; ++i) {
        scale = std::max(scale, std::abs(v[i]));
        diff = std::max(diff, std::abs(u[i] - v[i]));
      }
      const double relative = scale > 0 ? diff / scale : diff;
      *largest_array_diff = std::max(*largest_array_diff, relative);
      if (!(relative <= 1e-9)) out += path + ": arrays differ by " + std::to_string(relative) + " of their scale\n";
    } else if (x.is_object()) {
      for (auto it = y.begin(); it != y.end(); ++it)
        if (!x.contains(it.key())) out += path + "/" + it.key() + ": missing\n";
      for (auto it = x.begin(); it != x.end(); ++it) {
        if (!y.contains(it.key())) out += path + "/" + it.key() + ": not in the shipped model\n";
        else walk(it.value(), y[it.key()], path + "/" + it.key());
      }
    } else if (x.is_array()) {
      if (x.size() != y.size()) out += path + ": different lengths\n";
      for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) walk(x[i], y[i], path + "[" + std::to_string(i) + "]");
    } else if (x.is_number_float() || y.is_number_float()) {
      const double p = x.get<double>(), q = y.get<double>();
      if (!(std::abs(p - q) <= 1e-12 * std::max(std::abs(p), std::abs(q)))) out += path + ": " + x.dump() + " vs " + y.dump() + "\n";
    } else if (x != y) {
      out += path + ": " + x.dump() + " vs " + y.dump() + "\n";
    }
  };
  walk(a, b, "");
  return out;
}

TEST(DefaultModel, RebuildsFromSources) {
  AVHMM_REQUIRE_SHARED("data/grid_s1");
  const std::string dir = test::make_temp_dir("avhmm-default-model");
  ASSERT_EQ(run_make_model(dir + "/default.json", dir + "/work"), 0) << test::read_file_bytes(dir + "/work.log");
  for (const std::string name : {"default", "live"}) {
    const std::string shipped = std::string(AVHMM_SOURCE_DIR) + "/models/" + name, built = dir + "/" + name;
    const bool identical = test::read_file_bytes(built + ".json") == test::read_file_bytes(shipped + ".json") &&
                           test::read_file_bytes(built + ".bin") == test::read_file_bytes(shipped + ".bin");
    double largest = 0;
    const std::string differences = identical ? "" : model_differences(built, shipped, &largest);
    EXPECT_EQ(differences, "") << "models/" << name << ".* differ from what tools/make_model.sh builds: run `make model` "
                                  "and commit if the change is meant";
    if (!identical && differences.empty()) {
      std::printf("note: the rebuilt model equals models/%s.* to rounding (largest array difference %.2g of "
                  "its scale), not byte for byte: this platform rounds differently from the one that made it\n",
                  name.c_str(), largest);
    }
  }
  std::filesystem::remove_all(dir);
}

// Inverts `samples` at 11025 Hz with the default model; returns the exit code and output.
test::CliRun invert_samples(const std::string& dir, const std::string& name, std::vector<float> samples) {
  io::Audio audio;
  audio.sample_rate_hz = 11025;
  audio.samples = std::move(samples);
  EXPECT_TRUE(io::write_wav(dir + "/" + name + ".wav", audio).ok());
  return test::run_cli(std::string("invert ") + AVHMM_SOURCE_DIR + "/models/default.json " + dir + "/" + name +
                       ".wav -o " + dir + "/" + name + ".csv");
}

TEST(DefaultModel, SilenceAndClippedAudioGiveFiniteTracks) {
  const std::string dir = test::make_temp_dir("avhmm-bad-audio");
  std::vector<float> clipped(11025 * 2);
  for (size_t i = 0; i < clipped.size(); ++i) clipped[i] = std::sin(0.05 * i) > 0 ? 1.0f : -1.0f;  // full-scale square
  for (const auto& [name, samples] : {std::pair<std::string, std::vector<float>>{"silence", std::vector<float>(11025 * 2, 0.f)},
                                      {"clipped", clipped}}) {
    const auto run = invert_samples(dir, name, samples);
    ASSERT_EQ(run.exit_code, 0) << name << ": " << run.output;
    auto track = io::read_csv(dir + "/" + name + ".csv");
    ASSERT_TRUE(track.ok()) << track.message();
    EXPECT_EQ(track->values.rows(), 50) << name;  // 2 s at 25 fps
    EXPECT_TRUE(track->values.allFinite()) << name;
  }
  std::filesystem::remove_all(dir);
}

TEST(DefaultModel, AudioShorterThanTheContextWindowIsAClearError) {
  const std::string dir = test::make_temp_dir("avhmm-short-audio");
  // 0.2 s = 5 frames at 25 fps, fewer than the 2·tc + 1 = 7 frames of the context window.
  const auto run = invert_samples(dir, "short", std::vector<float>(2205, 0.1f));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("longer than the utterance"), std::string::npos) << run.output;
  std::filesystem::remove_all(dir);
}

// `avhmm eval ARGS --json` → the parsed JSON (empty on failure, with the output in *log).
nlohmann::json eval_json(const std::string& args, std::string* log) {
  const auto run = test::run_cli("eval " + args + " --json");
  *log += run.output;
  if (run.exit_code != 0) return nlohmann::json();
  const size_t start = run.output.find('{');
  return nlohmann::json::parse(run.output.substr(start == std::string::npos ? 0 : start), nullptr, false);
}

// The corpora of the real-voice figures, imported once for the tests below (GRID s1 and
// the EMA voices from ../shared), and the figures of one model on them.
class RealVoices : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test::shared_available("data/grid_s1")) return;  // each test then skips
    const std::string shared = test::shared_dir();
    dir_ = test::make_temp_dir("avhmm-real-voices");
    for (const auto& [corpus, source] :
         {std::pair<std::string, std::string>{"grid", "grid " + shared + "/data/grid_s1"},
          {"haskins", "ema " + shared + "/data/haskins_ieee --sensors UL,LL,JAW --frame-rate 25"},
          {"mocha", "ema " + shared + "/data/mocha_timit --sensors UL,LL,JAW --frame-rate 25"}}) {
      const auto imported = test::run_cli("corpus import " + source + " -o " + dir_ + "/" + corpus);
      if (imported.exit_code != 0) import_error_ += imported.output;
    }
  }
  static void TearDownTestSuite() {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  void SetUp() override {
    AVHMM_REQUIRE_SHARED("data/grid_s1");
    ASSERT_EQ(import_error_, "");
  }

  struct Scores {
    double acc = 0, grid_r = 0, ema_r = 0, ema_level = 0, latency_ms = 0;
  };
  // GRID s1 held out (pooled ACC, opening r) and the 5 EMA utterances (mean opening r, and
  // the level meter's on the same frames); `mode` is "" (batch) or " --streaming".
  static Scores score(const std::string& model, const std::string& mode) {
    Scores s;
    std::string log;
    const nlohmann::json grid = eval_json(model + " " + dir_ + "/grid --part test" + mode, &log);
    const nlohmann::json grid_opening = eval_json(model + " " + dir_ + "/grid --part test --opening" + mode, &log);
    EXPECT_TRUE(grid.is_object() && grid_opening.is_object()) << log;
    if (!grid.is_object() || !grid_opening.is_object()) return s;
    s.acc = grid["acc"];
    s.grid_r = grid_opening["opening_r"];
    if (grid.contains("latency_ms")) s.latency_ms = grid["latency_ms"];
    int utterances = 0;
    for (const std::string corpus : {"haskins", "mocha"}) {
      const nlohmann::json ema = eval_json(model + " " + dir_ + "/" + corpus + " --opening" + mode, &log);
      EXPECT_TRUE(ema.is_object()) << log;
      if (!ema.is_object()) return s;
      EXPECT_EQ(ema["measured_lips"], "outer") << "the EMA lip sensors sit on the outer lips";
      for (const auto& u : ema["utterances"]) {
        s.ema_r += u["opening_r"].get<double>();
        s.ema_level += u["level_r"].get<double>();
        ++utterances;
      }
    }
    EXPECT_EQ(utterances, 5);
    s.ema_r /= std::max(utterances, 1);
    s.ema_level /= std::max(utterances, 1);
    std::printf("%s%s: EMA voices lip-opening r %.3f, level meter %.3f; GRID held out r %.3f, ACC %.4f%s\n",
                std::filesystem::path(model).stem().c_str(), mode.c_str(), s.ema_r, s.ema_level, s.grid_r, s.acc,
                mode.empty() ? "" : (", latency " + std::to_string(std::lround(s.latency_ms)) + " ms").c_str());
    return s;
  }
  static std::string dir_, import_error_;
};
std::string RealVoices::dir_, RealVoices::import_error_;

// Real voices, batch and streaming (the page's settings): on held-out GRID s1 utterances
// (every 5th, never trained on) the lip opening follows the measured one closely and the
// visual track scores at least the paper-configuration figure of ACC 0.739; on the EMA
// voices (4 speakers, 5 utterances, none in training) the target: r >= 0.55 and at
// least 0.20 above the level meter on the same frames (0.598 batch and streaming, level 0.332).
TEST_F(RealVoices, DefaultModelFollowsThemBetterThanTheLevelMeter) {
  const std::string model = std::string(AVHMM_SOURCE_DIR) + "/models/default.json";
  for (const std::string mode : {"", " --streaming"}) {
    const Scores s = score(model, mode);
    EXPECT_GE(s.acc, 0.739) << mode;
    EXPECT_GE(s.grid_r, 0.85) << mode;
    EXPECT_GE(s.ema_r, 0.55) << mode;
    EXPECT_GE(s.ema_r, s.ema_level + 0.20) << mode;
  }
}

// The 9 speakers of talking_pd (continuous speech, development and evaluation only), scored
// with their sound tracks taken 120 ms later (their measured A/V offset, docs/corpus.md):
// the default model's mouth follows them better than the level meter (0.286 / 0.280
// streaming, level 0.211), where the model before the warped training copies gave 0.223.
TEST_F(RealVoices, DefaultModelFollowsTalkingPdBetterThanTheLevelMeter) {
  AVHMM_REQUIRE_SHARED("data/talking_pd/speakers.txt");
  const std::string dir = test::make_temp_dir("avhmm-talking-pd");
  const auto imported = test::run_cli("corpus import landmarks68 " + test::shared_dir() + "/data/talking_pd -o " + dir +
                                      "/tpd --frame-rate 25");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  const std::string model = std::string(AVHMM_SOURCE_DIR) + "/models/default.json";
  for (const std::string mode : {"", " --streaming"}) {
    std::string log;
    const nlohmann::json j = eval_json(model + " " + dir + "/tpd --opening --av-offset-ms 120" + mode, &log);
    ASSERT_TRUE(j.is_object()) << log;
    EXPECT_EQ(j["scored"], 11) << mode;
    std::printf("default%s on talking_pd at +120 ms: r %.3f, level meter %.3f\n", mode.c_str(),
                j["opening_r"].get<double>(), j["level_r"].get<double>());
    EXPECT_GE(j["opening_r"].get<double>(), j["level_r"].get<double>() + 0.04) << mode;
  }
  std::filesystem::remove_all(dir);
}

// Issue "Live mode": at most 100 ms of algorithmic latency, within 0.02 ACC (GRID s1 held
// out) and 0.03 lip-opening r (EMA voices) of the best tc = 5 batch model. That model is the
// same recipe at tc = 5 (N = 8, M = 2, c0, adaptive 2 s), mean of seeds 1-3 as
// docs/reproduction.md's "Accuracy against latency" measures it: ACC 0.749, EMA r 0.424.
TEST_F(RealVoices, LiveModelIsWithinTheBoundsOfTheBatchModelAt80Ms) {
  const std::string model = std::string(AVHMM_SOURCE_DIR) + "/models/live.json";
  const Scores s = score(model, " --streaming");  // at the model's own lag (0)
  EXPECT_GT(s.latency_ms, 0);
  EXPECT_LE(s.latency_ms, 100.0);
  EXPECT_GE(s.acc, 0.749 - 0.02);
  EXPECT_GE(s.ema_r, 0.424 - 0.03);
  EXPECT_GE(s.ema_r, s.ema_level + 0.05);
}

}  // namespace
}  // namespace avhmm
