// Clock-drift correction (take_to_corpus, training/take_corpus.h) on a real take: 100 GRID s1
// clips (../shared/data/grid_s1: speech and its tracked lips) laid back to back as one take
// of the page's, once with the microphone's clock in step with the camera's and once with it
// 5 % slow and 5 % fast. The drifted audio is made independently of the core's resampler:
// soxr (io::resample) reads the speech at rate · (1 + drift), as a microphone whose clock
// runs that much apart would have labelled it. Checked against the take in step:
//   - the corrected utterances' MFCCs (the features the model trains on) match closely,
//     and the uncorrected ones (the same take without its wall times) do not;
//   - a model trained on the corrected take scores the 20 held-out sentences (lip-opening r,
//     what the page reports) within 0.03 of the model trained on the take in step, and one
//     trained on the uncorrected take does not come near. (With 40 clips, 8 held out, two
//     models of the same take differing by 3e-4 s.d. in MFCC scored 0.05 apart: too few
//     sentences to tell 0.03.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/fap/fap_mapping.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/metrics.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/training/take_corpus.h"
#include "avhmm/training/train_corpus.h"
#include "avhmm/training/training_data.h"
#include "avhmm/visual/lip_opening.h"
#include "corpus/corpus_test_support.h"
#include "test_support.h"

namespace avhmm::corpus {
namespace {

constexpr int kClips = 100;
constexpr double kRate = 16000;   // GRID's audio
constexpr double kStart = 5;      // camera (and audio) time of the first press
constexpr double kWall0 = 1000;   // its wall time

struct Clip {
  std::vector<float> samples;
  Eigen::MatrixXd faces;  // [T, 60] at 25 fps
};

class TakeDriftGrid : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test::shared_available("data/grid_s1")) return;
    dir_ = new test::TempDir("take_drift_grid");
    GridImportOptions options;
    options.limit = kClips;
    ImportReport report;
    const Status s = import_grid(test::shared_dir() + "/data/grid_s1", *dir_ / "grid", false, options, &report);
    ASSERT_TRUE(s.ok()) << s.message();
    const CorpusInfo info = read_corpus_info(*dir_ / "grid").value();
    for (int i = 0; i < static_cast<int>(info.utterances.size()); ++i) {
      Utterance u = read_utterance(*dir_ / "grid", info, i).value();
      ASSERT_EQ(u.audio.sample_rate_hz, kRate);
      clips_.push_back({std::move(u.audio.samples), std::move(u.faces)});
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { AVHMM_REQUIRE_SHARED("data/grid_s1"); }

  // The take with the audio clock running `rate` times the camera's (1: in step). Camera
  // time L = wall − (kWall0 − kStart); the audio clock reads kStart + (w − kWall0) · rate. The
  // clips follow each other with 0.2 s between sentences; each clip's frames are at its
  // start + f / 25 on the camera's clock.
  static Take make_take(double rate, bool wall_times = true) {
    std::vector<float> content;  // the microphone's sound on the camera's clock from kStart, at kRate
    Take take;
    take.sample_rate_hz = kRate;
    take.audio_start_frame = static_cast<std::int64_t>(kStart * kRate);
    std::vector<Eigen::RowVectorXd> marks;
    for (const Clip& clip : clips_) {
      const double start = kStart + static_cast<double>(content.size()) / kRate;  // camera time
      const double end = start + static_cast<double>(clip.samples.size()) / kRate;
      content.insert(content.end(), clip.samples.begin(), clip.samples.end());
      content.resize(content.size() + static_cast<size_t>(0.2 * kRate), 0.0f);
      for (Eigen::Index f = 0; f < clip.faces.rows() && start + f / 25.0 <= end; ++f) {
        take.frame_times_s.push_back(start + f / 25.0);
        marks.push_back(clip.faces.row(f));
      }
      const auto audio_at = [&](double camera) { return kStart + (camera - kStart) * rate; };
      TakeSentence s{"c" + std::to_string(take.sentences.size()), "", audio_at(start), audio_at(end)};
      if (wall_times) {
        s.wall_start_s = start + kWall0 - kStart;
        s.wall_end_s = end + kWall0 - kStart;
      }
      take.sentences.push_back(s);
    }
    take.marks.resize(static_cast<Eigen::Index>(marks.size()), 60);
    for (size_t f = 0; f < marks.size(); ++f) take.marks.row(static_cast<Eigen::Index>(f)) = marks[f];
    if (rate == 1) {
      take.samples = std::move(content);
    } else {
      // Heard on a clock running `rate` times the camera's: `rate` samples per camera sample.
      auto drifted = io::resample(io::Audio{content, kRate}, kRate * rate);
      EXPECT_TRUE(drifted.ok()) << drifted.message();
      take.samples = std::move(drifted->samples);
    }
    return take;
  }

  static test::TempDir* dir_;
  static std::vector<Clip> clips_;
};
test::TempDir* TakeDriftGrid::dir_ = nullptr;
std::vector<Clip> TakeDriftGrid::clips_;

Eigen::MatrixXd mfcc_of(const TrainingUtterance& u) {
  MfccOptions o;
  o.sample_rate_hz = u.sample_rate_hz;
  o.frame_rate_hz = 25;
  return compute_mfcc(u.samples.data(), u.samples.size(), o).value();
}

// Mean over the take's frames of |Δ MFCC| / (the in-step take's standard deviation of that
// coefficient), over the frames both have.
double mfcc_error(const TakeCorpus& in_step, const TakeCorpus& other) {
  std::vector<Eigen::MatrixXd> a, b;
  for (const auto& u : in_step.corpus.utterances) a.push_back(mfcc_of(u));
  for (const auto& u : other.corpus.utterances) b.push_back(mfcc_of(u));
  Eigen::Index rows = 0;
  for (const auto& m : a) rows += m.rows();
  Eigen::MatrixXd all(rows, a[0].cols());
  rows = 0;
  for (const auto& m : a) all.middleRows(rows, m.rows()) = m, rows += m.rows();
  const Eigen::RowVectorXd sd = ((all.rowwise() - all.colwise().mean()).array().square().colwise().mean()).sqrt();
  double sum = 0;
  long n = 0;
  for (size_t u = 0; u < std::min(a.size(), b.size()); ++u) {
    const Eigen::Index t = std::min(a[u].rows(), b[u].rows());
    sum += ((a[u].topRows(t) - b[u].topRows(t)).array().abs().rowwise() / sd.array()).sum();
    n += t * a[u].cols();
  }
  return sum / static_cast<double>(n);
}

// Trains on the take's training sentences, scores the held-out ones: the mean lip-opening r
// (what the page's lipOpeningScore and `avhmm eval --opening` compute).
double held_out_r(const TakeCorpus& take, int iterations = 20) {
  const int kept = static_cast<int>(take.corpus.utterances.size()), train = kept - take.held_out;
  std::vector<int> train_ids, test_ids;
  for (int i = 0; i < kept; ++i) (i < train ? train_ids : test_ids).push_back(i);
  TrainingOptions options;
  options.baum_welch.max_iterations = iterations;
  auto model = train_corpus(take.corpus, train_ids, options);
  EXPECT_TRUE(model.ok()) << model.message();
  if (!model.ok()) return NAN;
  const MarkLayout& marks = take.corpus.layout.marks;
  auto opening = find_lip_opening_marks(marks, known_feature_points(marks.names)).value();
  auto features = corpus_features(take.corpus, test_ids, model->mfcc, &model->basis.head).value();
  auto conditional = make_conditional_model(model->av).value();
  OfflineLipSyncOptions lip_sync = OfflineLipSyncOptions::ForModel(*model);
  lip_sync.compute_faps = false;
  double sum = 0;
  int scored = 0;
  for (const UtteranceFeatures& u : features.utterances) {
    auto track = lip_sync_offline(*model, conditional, u.mfcc, lip_sync).value();
    const Eigen::Index frames = std::min(track.faces.rows(), u.faces.rows());
    auto r = pearson_correlation(lip_opening(model->basis.marks, opening, track.faces).head(frames),
                                 lip_opening(marks, opening, u.faces).head(frames));
    if (r.ok()) sum += *r, ++scored;
  }
  EXPECT_GT(scored, 0);
  return sum / scored;
}

TEST_F(TakeDriftGrid, TheCorrectedAudioMatchesTheTakeInStep) {
  auto in_step = take_to_corpus(make_take(1));
  ASSERT_TRUE(in_step.ok()) << in_step.message();
  ASSERT_EQ(in_step->corpus.utterances.size(), static_cast<size_t>(kClips));
  EXPECT_FALSE(in_step->clock_corrected);  // nothing to correct: cut exactly
  for (const double rate : {0.95, 1.05}) {
    auto corrected = take_to_corpus(make_take(rate));
    ASSERT_TRUE(corrected.ok()) << corrected.message();
    EXPECT_NEAR(corrected->clock_drift, rate - 1, 1e-9);
    EXPECT_TRUE(corrected->clock_corrected && corrected->in_sync);
    ASSERT_EQ(corrected->corpus.utterances.size(), static_cast<size_t>(kClips));
    for (int u = 0; u < kClips; ++u) {
      EXPECT_EQ(corrected->corpus.utterances[u].samples.size(), in_step->corpus.utterances[u].samples.size());
      const Eigen::MatrixXd &a = corrected->corpus.utterances[u].faces, &b = in_step->corpus.utterances[u].faces;
      ASSERT_EQ(a.rows(), b.rows()) << u;
      const Eigen::ArrayXXd d = (a - b).array().abs();
      EXPECT_LT(d.isNaN().select(0, d).maxCoeff(), 1e-6) << "utterance " << u << " row " << a.rows();
      // A clip's last frame may fall just past its last tracked frame after the ~1e-13 s the
      // clock map's arithmetic moves the sentence's start: at most one frame more missing.
      EXPECT_LE(std::abs(a.array().isNaN().count() - b.array().isNaN().count()), a.cols()) << u;
    }
    auto uncorrected = take_to_corpus(make_take(rate, false));
    ASSERT_TRUE(uncorrected.ok()) << uncorrected.message();
    const double error = mfcc_error(*in_step, *corrected), before = mfcc_error(*in_step, *uncorrected);
    std::printf("audio clock x%.2f: MFCC error %.4f corrected, %.4f uncorrected (of a coefficient's s.d.)\n", rate, error, before);
    EXPECT_LT(error, 0.05) << "rate " << rate;
    EXPECT_GT(before, 10 * error) << "rate " << rate;
  }
}

TEST_F(TakeDriftGrid, AModelTrainedOnTheCorrectedTakeScoresAsTheTakeInStep) {
  auto in_step = take_to_corpus(make_take(1));
  ASSERT_TRUE(in_step.ok()) << in_step.message();
  ASSERT_EQ(in_step->held_out, 20);
  const double r_in_step = held_out_r(*in_step);
  std::printf("held-out r: %.4f in step\n", r_in_step);
  EXPECT_GT(r_in_step, 0.4);  // a model that follows the lips at all
  for (const double rate : {0.95, 1.05}) {
    auto corrected = take_to_corpus(make_take(rate));
    ASSERT_TRUE(corrected.ok()) << corrected.message();
    const double r = held_out_r(*corrected);
    std::printf("held-out r: %.4f with the audio clock x%.2f, corrected\n", r, rate);
    // Without the correction (the same take without its wall times) the model is useless.
    auto uncorrected = take_to_corpus(make_take(rate, false));
    ASSERT_TRUE(uncorrected.ok()) << uncorrected.message();
    const double r_uncorrected = held_out_r(*uncorrected);
    std::printf("held-out r: %.4f with the audio clock x%.2f, uncorrected\n", r_uncorrected, rate);
    EXPECT_LT(r_uncorrected, r_in_step - 0.3) << "rate " << rate;
    EXPECT_NEAR(r, r_in_step, 0.03) << "rate " << rate;
  }
}

}  // namespace
}  // namespace avhmm::corpus
