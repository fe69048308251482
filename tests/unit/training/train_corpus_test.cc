// Training from an in-memory corpus (core/avhmm/training): on a small synthetic corpus
// (no ../shared), the one call equals its stages composed by hand, progress runs through
// the stages in order, a callback can cancel, and bad input is refused naming the
// utterance and field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "avhmm/model/model.h"
#include "avhmm/training/corpus_faces.h"
#include "avhmm/training/train_corpus.h"

namespace avhmm {
namespace {

constexpr double kSampleRate = 11025;
constexpr double kFrameRate = 30;

// Four 2-D lip marks whose opening follows the loudness of a vowel-like tone: utterance u
// of `frames` video frames says "a" at a pitch and rhythm of its own, with a head shift
// that the translation head reference removes (the nose tip does not move with speech).
TrainingCorpus synthetic_corpus(int utterances = 5, int frames = 45) {
  TrainingCorpus corpus;
  corpus.name = "synthetic";
  corpus.layout.frame_rate_hz = kFrameRate;
  corpus.layout.marks.names = {"lip_corner_right", "lip_corner_left", "upper_lip_outer_mid", "lower_lip_outer_mid",
                               "nose_tip"};
  corpus.layout.marks.dim = 2;
  corpus.layout.units = "px";
  corpus.layout.reference_marks = {"nose_tip"};
  corpus.layout.head_motion = HeadMotion::kTranslation;
  corpus.layout.neutral.method = NeutralMethod::kFirstLast;
  corpus.layout.neutral.count = 3;
  const int P = corpus.layout.marks.num_marks();
  for (int u = 0; u < utterances; ++u) {
    TrainingUtterance t;
    t.id = "utt" + std::to_string(u);
    t.sample_rate_hz = kSampleRate;
    const int n = static_cast<int>(frames * kSampleRate / kFrameRate);
    const double rhythm = 2.0 + 0.7 * u;  // syllables per second
    const auto envelope = [&](double time) {
      const double s = std::sin(M_PI * rhythm * time);
      return time < 0.1 || time > frames / kFrameRate - 0.1 ? 0.0 : s * s;
    };
    t.samples.resize(n);
    for (int i = 0; i < n; ++i) {
      const double time = i / kSampleRate;
      const double voice = std::sin(2 * M_PI * (120 + 15 * u) * time) + 0.5 * std::sin(2 * M_PI * 700 * time) +
                           0.3 * std::sin(2 * M_PI * (1100 + 200 * u) * time);
      t.samples[i] = static_cast<float>(0.2 * envelope(time) * voice + 1e-3 * std::sin(2 * M_PI * 3000 * time * (i % 7)));
    }
    t.faces.resize(frames, P * 2);
    for (int f = 0; f < frames; ++f) {
      const double open = 10 * envelope(f / kFrameRate);
      const double spread = 2 * std::sin(0.3 * f + u);
      const double shift_x = 3 * u, shift_y = 0.1 * f;
      const double x[] = {-25 - spread, 25 + spread, 0, 0, 0};
      const double y[] = {0, 0, -5 - 0.3 * open, 5 + open, -40};
      for (int p = 0; p < P; ++p) {
        t.faces(f, p) = 100 + x[p] + shift_x;
        t.faces(f, P + p) = 120 + y[p] + shift_y;
      }
    }
    corpus.utterances.push_back(std::move(t));
  }
  corpus.utterances[1].faces.row(7).setConstant(std::numeric_limits<double>::quiet_NaN());  // a missing frame
  return corpus;
}

TrainingOptions small_options() {
  TrainingOptions o;
  o.hmm.states = 3;
  o.hmm.mixtures = 1;
  o.hmm.covariance = CovarianceType::kDiagonal;
  o.hmm.context = ContextWindow::symmetric(1);
  o.baum_welch.max_iterations = 4;
  o.baum_welch.kernel = ProjectionKernel::kPortable;
  o.date = "2025-12-13T00:00:00Z";
  return o;
}

TEST(TrainCorpus, TrainsAValidModelWithFapsFromTheLayout) {
  const TrainingCorpus corpus = synthetic_corpus();
  TrainingSummary summary;
  auto model = train_corpus(corpus, {}, small_options(), {}, &summary);
  ASSERT_TRUE(model.ok()) << model.message();
  EXPECT_TRUE(validate_model(*model).ok());
  EXPECT_EQ(model->provenance.date, "2025-12-13T00:00:00Z");
  EXPECT_EQ(model->provenance.corpus, "synthetic");
  EXPECT_EQ(model->av.hmm.num_states(), 3);
  EXPECT_EQ(summary.components, 2);
  EXPECT_EQ(summary.basis_report.frames_skipped, 1);
  EXPECT_TRUE(summary.has_fap) << summary.fap_note;
  EXPECT_EQ(static_cast<int>(summary.report.iterations.size()), model->provenance.iterations);
  // Baum-Welch never lowers the likelihood.
  for (size_t i = 1; i < summary.report.iterations.size(); ++i)
    EXPECT_GE(summary.report.iterations[i].log_likelihood, summary.report.iterations[i - 1].log_likelihood - 1e-6);
  auto files = serialize_model(*model);
  ASSERT_TRUE(files.ok()) << files.message();
  auto loaded = load_model(files->json, files->blob);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
}

TEST(TrainCorpus, EqualsItsStagesComposedByHand) {
  const TrainingCorpus corpus = synthetic_corpus();
  TrainingOptions options = small_options();
  options.adapt_seconds = 1;
  options.smoothing = 1;
  options.streaming_lag = 2;
  auto one_call = train_corpus(corpus, {0, 2, 3, 4}, options);
  ASSERT_TRUE(one_call.ok()) << one_call.message();

  MfccOptions mfcc = options.mfcc;
  mfcc.frame_rate_hz = kFrameRate;
  auto features = corpus_features(corpus, {0, 2, 3, 4}, mfcc, nullptr);
  ASSERT_TRUE(features.ok()) << features.message();
  VisualBasisOptions basis_options;
  basis_options.num_components = options.components;
  basis_options.ica.seed = options.hmm.seed;
  auto prepared = prepare_training(std::move(features).value(), mfcc, basis_options);
  ASSERT_TRUE(prepared.ok()) << prepared.message();
  prepared->normalization.adapt_time_constant_frames = kFrameRate;
  prepared->normalization.adapt_prior_frames = kFrameRate;
  prepared->normalization.adapt_variance = true;
  auto by_hand = train_model(*prepared, options.hmm, options.baum_welch, corpus.name, options.date);
  ASSERT_TRUE(by_hand.ok()) << by_hand.message();
  by_hand->inversion.lag_frames = 2;
  by_hand->inversion.smoothing_sigma_frames = 1;

  auto a = serialize_model(*one_call);
  auto b = serialize_model(*by_hand);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->json, b->json);
  EXPECT_EQ(a->blob, b->blob);
  // The head reference comes from every utterance, also the one not trained on.
  auto faces = normalize_corpus_faces(corpus, nullptr);
  ASSERT_TRUE(faces.ok());
  EXPECT_EQ(one_call->basis.head.positions, faces->head.positions);
}

TEST(TrainCorpus, ReportsTheStagesInOrder) {
  const TrainingCorpus corpus = synthetic_corpus(3);
  TrainingOptions options = small_options();
  options.augment_warp = {1.1};  // 0.9 would read above Nyquist at 11025 Hz
  options.baum_welch.tolerance = 0;  // all 4 iterations
  std::vector<std::string> events;
  auto model = train_corpus(corpus, {}, options, [&](const TrainingProgress& p) {
    events.push_back(std::string(training_stage_name(p.stage)) + " " + std::to_string(p.done) + "/" +
                     std::to_string(p.total));
    return true;
  });
  ASSERT_TRUE(model.ok()) << model.message();
  const std::vector<std::string> expected = {
      "features 0/6", "features 1/6", "features 2/6", "features 3/6", "features 4/6", "features 5/6",
      "features 6/6", "basis 0/1", "basis 1/1", "baum-welch 0/4", "baum-welch 1/4", "baum-welch 2/4",
      "baum-welch 3/4", "baum-welch 4/4"};
  EXPECT_EQ(events, expected);
  EXPECT_EQ(model->provenance.corpus, "synthetic + copies with the filterbank warped by 1.1");
}

TEST(TrainCorpus, AProgressCallbackReturningFalseCancels) {
  const TrainingCorpus corpus = synthetic_corpus(3);
  for (const std::string& stop_at : {"features 2", "basis 0", "baum-welch 0", "baum-welch 2"}) {
    int calls_after = 0;
    bool stopped = false;
    auto model = train_corpus(corpus, {}, small_options(), [&](const TrainingProgress& p) {
      if (stopped) ++calls_after;
      const std::string at = std::string(training_stage_name(p.stage)) + " " + std::to_string(p.done);
      if (at == stop_at) stopped = true;
      return !stopped;
    });
    ASSERT_FALSE(model.ok()) << stop_at;
    EXPECT_EQ(model.message(), kTrainingCancelled) << stop_at;
    EXPECT_TRUE(stopped) << stop_at;
    EXPECT_EQ(calls_after, 0) << stop_at << ": no progress after the cancel";
  }
}

// --augment: copies under acoustic conditions, cut at the same missing frame as their clean
// twins. Per condition, each state gains one Gaussian (M = 1 + 2 here); shared keeps M and
// moves the Gaussians; the provenance names the conditions; babble without voices is refused.
TEST(TrainCorpus, AugmentedCopiesTrainOnTheirCleanTwins) {
  const TrainingCorpus corpus = synthetic_corpus();
  TrainingOptions o = small_options();
  auto clean = train_corpus(corpus, {}, o);
  ASSERT_TRUE(clean.ok()) << clean.message();
  o.augment = "pink:10..20,room:0.3";
  auto per_condition = train_corpus(corpus, {}, o);
  ASSERT_TRUE(per_condition.ok()) << per_condition.message();
  EXPECT_EQ(per_condition->av.hmm.num_mixtures(), 3);
  EXPECT_NE(per_condition->provenance.corpus.find("copies under pink:10..20, room:0.3 on their clean twins' posteriors"),
            std::string::npos)
      << per_condition->provenance.corpus;
  // The clean Gaussians are kept as they were, their weights scaled by the clean share.
  const GmmHmm& a = clean->av.hmm;
  const GmmHmm& b = per_condition->av.hmm;
  for (int j = 0; j < a.num_states(); ++j) {
    EXPECT_LT((b.means.row(b.component(j, 0)) - a.means.row(a.component(j, 0))).cwiseAbs().maxCoeff(), 1e-9) << j;
    EXPECT_GT(b.weights(j, 1) + b.weights(j, 2), 0.0) << j;
  }
  o.augment_mode = TrainingOptions::AugmentMode::kShared;
  auto shared = train_corpus(corpus, {}, o);
  ASSERT_TRUE(shared.ok()) << shared.message();
  EXPECT_EQ(shared->av.hmm.num_mixtures(), 1);
  EXPECT_GT((shared->av.hmm.means - a.means).cwiseAbs().maxCoeff(), 1e-6);  // the copies moved them
  o.augment = "babble:10";
  auto refused = train_corpus(corpus, {}, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("voices"), std::string::npos) << refused.message();
  o.augment = "pink:oops";
  EXPECT_NE(validate_training_options(o).message().find("augment"), std::string::npos);
}

TEST(TrainCorpus, RefusesBadInputNamingTheUtteranceAndField) {
  const auto message = [](TrainingCorpus corpus, TrainingOptions options = small_options()) {
    auto model = train_corpus(corpus, {}, options);
    return model.ok() ? std::string("ok") : model.message();
  };
  TrainingCorpus wide = synthetic_corpus(3);
  wide.utterances[2].faces.conservativeResize(Eigen::NoChange, 11);
  EXPECT_EQ(message(wide), "utterance utt2: faces has 11 columns, expected P·dim = 5·2 = 10");

  TrainingCorpus nan = synthetic_corpus(3);
  nan.utterances[1].samples[123] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(message(nan), "utterance utt1: samples[123] is not finite");

  TrainingCorpus short_one = synthetic_corpus(3);
  short_one.utterances[0].faces.conservativeResize(1, Eigen::NoChange);
  EXPECT_EQ(message(short_one), "utterance utt0: faces has 1 frames, expected at least 2");

  TrainingCorpus mute = synthetic_corpus(3);
  mute.utterances[2].samples.resize(mute.utterances[2].samples.size() / 2);
  EXPECT_NE(message(mute).find("utterance utt2: samples last"), std::string::npos) << message(mute);

  TrainingCorpus no_rate = synthetic_corpus(3);
  no_rate.utterances[0].sample_rate_hz = 0;
  EXPECT_EQ(message(no_rate), "utterance utt0: sample_rate_hz 0.000000, expected a positive number");

  TrainingOptions zero_states = small_options();
  zero_states.hmm.states = 0;
  EXPECT_EQ(message(synthetic_corpus(3), zero_states), "training options: states 0, expected at least 1");
}

}  // namespace
}  // namespace avhmm
