#include "avhmm/training/train_corpus.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "avhmm/augment/condition.h"
#include "avhmm/common/random.h"
#include "avhmm/inversion/trajectory.h"
#include "avhmm/inversion/visual_smoothing.h"

namespace avhmm {

const char* training_stage_name(TrainingStage stage) {
  switch (stage) {
    case TrainingStage::kFeatures: return "features";
    case TrainingStage::kBasis: return "basis";
    case TrainingStage::kBaumWelch: return "baum-welch";
  }
  return "?";
}

Status validate_training_options(const TrainingOptions& o) {
  const auto bad = [](const std::string& what) { return Status::Error("training options: " + what); };
  if (o.hmm.states < 1) return bad("states " + std::to_string(o.hmm.states) + ", expected at least 1");
  if (o.hmm.mixtures < 1) return bad("mixtures " + std::to_string(o.hmm.mixtures) + ", expected at least 1");
  if (o.hmm.audio_dims < 0) return bad("audioDims " + std::to_string(o.hmm.audio_dims) + ", expected 0 or more");
  if (o.hmm.visual_deltas < 0 || o.hmm.visual_deltas > kMaxVisualDeltas)
    return bad("visualDeltas " + std::to_string(o.hmm.visual_deltas) + ", expected 0.." + std::to_string(kMaxVisualDeltas));
  if (o.components < 0) return bad("components " + std::to_string(o.components) + ", expected 0 (by variance) or more");
  if (!(o.frame_rate_hz >= 0) || !std::isfinite(o.frame_rate_hz))
    return bad("frameRateHz " + std::to_string(o.frame_rate_hz) + ", expected 0 (the corpus's) or a positive rate");
  if (!(o.adapt_seconds >= 0 && o.adapt_seconds <= 3600))
    return bad("adaptSeconds " + std::to_string(o.adapt_seconds) + ", expected 0..3600");
  if (!(o.adapt_prior_seconds <= 3600) || std::isnan(o.adapt_prior_seconds))
    return bad("adaptPriorSeconds " + std::to_string(o.adapt_prior_seconds) + ", expected at most 3600");
  for (double w : o.augment_warp)
    if (!(w >= 0.7 && w <= 1.4)) return bad("augmentWarp " + std::to_string(w) + ", expected 0.7..1.4");
  if (!o.augment.empty()) {
    auto ranges = parse_condition_ranges(o.augment);
    if (!ranges.ok()) return bad("augment: " + ranges.message());
    if (needs_voices(*ranges) && o.augment_voices.empty())
      return bad("augment '" + o.augment + "' has babble, expected voices to make it of (--voices)");
  }
  if (!(o.hmm.twin_weight >= 0 && o.hmm.twin_weight <= 10))
    return bad("augmentWeight " + std::to_string(o.hmm.twin_weight) + ", expected 0..10");
  if (o.streaming_lag > kMaxModelLagFrames)
    return bad("streamingLag " + std::to_string(o.streaming_lag) + ", expected at most " + std::to_string(kMaxModelLagFrames));
  if (o.streaming_history > kMaxModelLagFrames)
    return bad("streamingHistory " + std::to_string(o.streaming_history) + ", expected at most " +
               std::to_string(kMaxModelLagFrames));
  if (o.streaming_iterations > 1000)
    return bad("streamingIterations " + std::to_string(o.streaming_iterations) + ", expected at most 1000");
  if (!(o.smoothing >= 0 && o.smoothing <= kMaxSmoothingSigmaFrames))
    return bad("smoothing " + std::to_string(o.smoothing) + ", expected 0.." + std::to_string(kMaxSmoothingSigmaFrames));
  if (o.baum_welch.max_iterations < 0)
    return bad("iterations " + std::to_string(o.baum_welch.max_iterations) + ", expected 0 or more");
  return Status::Ok();
}

Result<Model> train_corpus(const TrainingCorpus& corpus, const std::vector<int>& utterances,
                           const TrainingOptions& options, const TrainingProgressFn& progress,
                           TrainingSummary* summary) {
  AVHMM_RETURN_IF_ERROR(validate_training_options(options));
  HmmConfiguration configuration = options.hmm;
  configuration.twin_components = options.augment_mode == TrainingOptions::AugmentMode::kPerCondition ||
                                  options.augment_mode == TrainingOptions::AugmentMode::kOneComponent;
  TrainingSummary local;
  if (!summary) summary = &local;
  bool cancelled = false;
  // Reports and remembers a cancel; true = go on.
  const auto report = [&](TrainingStage stage, int done, int total) {
    if (progress && !cancelled && !progress({stage, done, total})) cancelled = true;
    return !cancelled;
  };
  std::vector<int> selected = utterances;
  if (selected.empty()) {
    selected.resize(corpus.utterances.size());
    std::iota(selected.begin(), selected.end(), 0);
  }
  MfccOptions mfcc = options.mfcc;
  mfcc.frame_rate_hz = options.frame_rate_hz > 0 ? options.frame_rate_hz : corpus.layout.frame_rate_hz;

  std::vector<ConditionRange> conditions;
  if (!options.augment.empty()) AVHMM_ASSIGN(conditions, parse_condition_ranges(options.augment));
  const int passes = 1 + static_cast<int>(options.augment_warp.size() + conditions.size());
  const int per_pass = static_cast<int>(selected.size());
  int pass = 0;
  const auto feature_progress = [&](int done, int) { return report(TrainingStage::kFeatures, pass * per_pass + done, passes * per_pass); };
  if (!report(TrainingStage::kFeatures, 0, passes * per_pass)) return Status::Error(kTrainingCancelled);
  auto features = corpus_features(corpus, selected, mfcc, nullptr, feature_progress);
  if (cancelled) return Status::Error(kTrainingCancelled);
  if (!features.ok()) return features.status();
  std::string warps;  // "0.9, 1.1", for the ids of the copies and the provenance
  for (double warp : options.augment_warp) {
    ++pass;
    // The model's own front end stays unwarped; only these copies' features are.
    MfccOptions warped = mfcc;
    warped.warp_factor = warp;
    std::ostringstream factor;
    factor << warp;
    warps += (warps.empty() ? "" : ", ") + factor.str();
    auto copy = corpus_features(corpus, selected, warped, nullptr, feature_progress);
    if (cancelled) return Status::Error(kTrainingCancelled);
    if (!copy.ok()) return copy.status();
    for (UtteranceFeatures& u : copy->utterances) {
      u.id += "@warp" + factor.str();
      features->utterances.push_back(std::move(u));
    }
  }

  // Acoustic conditions: the same utterances heard through noise, rooms and channels, each
  // paired with the faces (and, unless asked otherwise, the posteriors) of its clean twin.
  std::string condition_names;
  for (size_t c = 0; c < conditions.size(); ++c) {
    ++pass;
    TrainingCorpus degraded = corpus;
    for (size_t i = 0; i < selected.size(); ++i) {
      TrainingUtterance& u = degraded.utterances[static_cast<size_t>(selected[i])];
      // Per utterance and condition: its draw of the range and its noise, from the seed.
      Random random(options.hmm.seed * 0x9E3779B97F4A7C15ull + 1000003ull * (c + 1) + i);
      const AcousticCondition condition = draw_condition(conditions[c], random.uniform());
      auto samples = apply_condition(u.samples, u.sample_rate_hz, condition, random.below(1ull << 62), &options.augment_voices);
      if (!samples.ok()) return Status::Error("augment, utterance " + u.id + ": " + samples.message());
      u.samples = std::move(samples).value();
    }
    condition_names += (condition_names.empty() ? "" : ", ") + condition_range_name(conditions[c]);
    auto copy = corpus_features(degraded, selected, mfcc, nullptr, feature_progress);
    if (cancelled) return Status::Error(kTrainingCancelled);
    if (!copy.ok()) return copy.status();
    for (size_t i = 0; i < copy->utterances.size(); ++i) {
      UtteranceFeatures& u = copy->utterances[i];
      u.id += "@" + condition_range_name(conditions[c]);
      u.twin_of = options.augment_mode == TrainingOptions::AugmentMode::kOwn ? -1 : static_cast<int>(i);
      u.twin_group = options.augment_mode == TrainingOptions::AugmentMode::kPerCondition ? static_cast<int>(c) : 0;
      features->utterances.push_back(std::move(u));
    }
  }

  if (!report(TrainingStage::kBasis, 0, 1)) return Status::Error(kTrainingCancelled);
  VisualBasisOptions basis_options;
  basis_options.num_components = options.components;
  basis_options.ica.seed = options.hmm.seed;
  auto prepared = prepare_training(std::move(features).value(), mfcc, basis_options);
  if (!prepared.ok()) return prepared.status();
  if (options.adapt_seconds > 0) {
    FeatureNormalization& n = prepared->normalization;
    n.adapt_time_constant_frames = std::max(1.0, options.adapt_seconds * mfcc.frame_rate_hz);
    n.adapt_prior_frames =
        (options.adapt_prior_seconds >= 0 ? options.adapt_prior_seconds : options.adapt_seconds) * mfcc.frame_rate_hz;
    n.adapt_variance = !options.adapt_mean_only;
  }
  summary->components = prepared->basis.num_components();
  summary->basis_report = prepared->basis_report;
  summary->has_fap = prepared->fap.has_value();
  summary->fap_note = prepared->fap_note;
  if (!report(TrainingStage::kBasis, 1, 1)) return Status::Error(kTrainingCancelled);

  BaumWelchOptions baum_welch = options.baum_welch;
  const int iterations = baum_welch.max_iterations;
  if (!report(TrainingStage::kBaumWelch, 0, iterations)) return Status::Error(kTrainingCancelled);
  baum_welch.progress = [&, caller = options.baum_welch.progress](const IterationReport& r) {
    if (caller) caller(r);
    report(TrainingStage::kBaumWelch, r.iteration + 1, iterations);
  };
  baum_welch.stop_requested = [&, caller = options.baum_welch.stop_requested] {
    return cancelled || (caller && caller());
  };
  std::string corpus_name = corpus.name;
  if (!warps.empty()) corpus_name += " + copies with the filterbank warped by " + warps;
  if (!condition_names.empty())
    corpus_name += " + copies under " + condition_names +
                   (options.augment_mode == TrainingOptions::AugmentMode::kOwn ? "" : " on their clean twins' posteriors");
  auto model = train_model(*prepared, configuration, baum_welch, corpus_name, options.date, &summary->report);
  if (!model.ok()) return model.status();
  if (cancelled) return Status::Error(kTrainingCancelled);
  model->provenance.notice = options.notice;
  if (options.streaming_lag >= 0) model->inversion.lag_frames = options.streaming_lag;
  if (options.streaming_history >= 0) model->inversion.history_frames = options.streaming_history;
  if (options.streaming_iterations >= 1) model->inversion.iterations = options.streaming_iterations;
  model->inversion.smoothing_sigma_frames = options.smoothing;
  AVHMM_RETURN_IF_ERROR(validate_model(*model));
  return model;
}

}  // namespace avhmm
