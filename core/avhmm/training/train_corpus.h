// The whole of stage 1 as one call, `avhmm train` and the page's trainer alike: an
// in-memory corpus (training_corpus.h) → features (training_data.h) → visual basis, MFCC
// normalisation and AV-HMM (train_model.h) → a complete Model, with the CLI's options and
// their defaults (docs/cli.md), progress per stage and cancellation.
//
// Stages, in order, each reported as (stage, done, total):
//   features    one step per utterance and copy (1 + augment_warp.size() + the number of
//               --augment conditions passes)
//   basis       0/1 then 1/1: head-normalised deformations → PCA + FastICA, normalisation
//   baum-welch  0/max_iterations before the first iteration, then after every iteration
// A progress callback that returns false cancels: training stops at the next check
// (between utterances, between stages, between Baum-Welch iterations) and returns the
// Status kTrainingCancelled (hmm/baum_welch.h).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/model/model.h"
#include "avhmm/training/train_model.h"
#include "avhmm/training/training_corpus.h"

namespace avhmm {

enum class TrainingStage { kFeatures, kBasis, kBaumWelch };
const char* training_stage_name(TrainingStage stage);  // "features" | "basis" | "baum-welch"

struct TrainingProgress {
  TrainingStage stage = TrainingStage::kFeatures;
  int done = 0;
  int total = 0;
};

// Returns false to cancel. May be empty.
using TrainingProgressFn = std::function<bool(const TrainingProgress&)>;

// `avhmm train`'s options (its flag names in brackets), defaults as the CLI's.
struct TrainingOptions {
  HmmConfiguration hmm;  // --states 4, --mixtures 2, --covariance full, --context 5, --seed 1, --audio-dims 0
  int components = 2;    // -K: visual components K (FastICA takes hmm.seed too)
  // The front end: --num-ceps, --c0, --window, --high-freq (the rest: MfccOptions defaults).
  // Its sample_rate_hz is replaced by each utterance's and its frame_rate_hz by frame_rate_hz.
  MfccOptions mfcc;
  double frame_rate_hz = 0;         // --frame-rate: 0 = the corpus's
  double adapt_seconds = 0;         // --adapt-seconds: adaptive CMVN time constant (s); 0 = fixed statistics
  double adapt_prior_seconds = -1;  // --adapt-prior-seconds: < 0 = adapt_seconds
  bool adapt_mean_only = false;     // --adapt-mean-only
  std::vector<double> augment_warp;  // --augment-warp: filterbank-warped copies of the audio (VTLN)
  // --augment: acoustic conditions (augment/condition.h: ranges or a named recipe), one copy
  // of every utterance per condition, its numbers drawn per utterance from hmm.seed; each copy
  // is trained on its clean twin's posteriors (hmm/twin_reestimation.h; twin weight in
  // hmm.twin_weight, --augment-weight) as augment_mode says. "" = none.
  std::string augment;
  // --augment-mode: kPerCondition, Gaussians of their own per condition and state (M grows
  // by the number of conditions); kOneComponent, one more Gaussian per state for all of
  // them; kShared, accumulated into the clean Gaussians; kOwn, plain extra utterances with
  // their own posteriors (for comparison: it lets the states specialise on conditions).
  enum class AugmentMode { kPerCondition, kOneComponent, kShared, kOwn };
  AugmentMode augment_mode = AugmentMode::kPerCondition;
  // --voices: the other talkers babble is made of, at the corpus's sample rate (the CLI reads
  // and resamples them); needed when `augment` has babble.
  std::vector<std::vector<float>> augment_voices;
  int streaming_lag = -1;            // --streaming-lag: < 0 = not stored
  int streaming_history = -1;        // --streaming-history: < 0 = not stored
  int streaming_iterations = -1;     // --streaming-iterations: < 1 = not stored
  double smoothing = 0;              // --smoothing: sigma in frames stored in the model
  std::string notice;                // --notice: provenance
  std::string date;                  // provenance.date (UTC ISO 8601): the caller's clock
  // --iterations 20, --tolerance, --ridge, --variance-floor, --kernel; parallel_for; its
  // progress, if any, is called after every iteration as well.
  BaumWelchOptions baum_welch;
};

// What training measured, filled in as the stages finish (the basis fields before the
// Baum-Welch stage starts, so that a progress callback may print them).
struct TrainingSummary {
  int components = 0;  // K of the basis
  VisualBasisReport basis_report;
  bool has_fap = false;
  std::string fap_note;  // why there is no FAP mapping
  TrainingReport report;
};

// Checks the options alone, naming the bad one by its trainModel (JS) name, which is the
// CLI flag's in camelCase (e.g. "adaptSeconds -1, expected 0..3600"); the CLI's own checks
// catch these first.
Status validate_training_options(const TrainingOptions& options);

// Trains on corpus.utterances[i] for i in `utterances` (empty: all); the faces of every
// utterance still shape the head reference (corpus_features). `summary` may be null.
Result<Model> train_corpus(const TrainingCorpus& corpus, const std::vector<int>& utterances,
                           const TrainingOptions& options, const TrainingProgressFn& progress = {},
                           TrainingSummary* summary = nullptr);

}  // namespace avhmm
