// Scoring a model on held-out audio-visual data, as the paper does: estimate every test
// utterance's visual track from its audio alone, compare with the track fitted to its
// marks, and report AMSE ε and ACC ρ (eqs. 11, 12) pooled over all test frames — the
// paper's headline figures — and per utterance (each normalised by its own σ; not
// comparable to the pooled ones, see docs/accuracy.md).
#pragma once

#include <string>
#include <vector>

#include "avhmm/inversion/baselines.h"
#include "avhmm/inversion/metrics.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "avhmm/model/model.h"
#include "avhmm/pipeline/dataset.h"
#include "avhmm/engine/offline_lip_sync.h"

namespace avhmm::pipeline {

// How the tracks are estimated: the core's offline pipeline options (method, batch EM,
// streaming); evaluation runs lip_sync_offline on the corpus's MFCC frames.
using EvaluationOptions = OfflineLipSyncOptions;

struct UtteranceEvaluation {
  std::string id;
  int frames = 0;               // scored frames (finite truth)
  bool scored = false;          // false when its own σ is 0 (e.g. a still utterance)
  InversionScores scores;       // per-utterance ε, ρ
  Eigen::MatrixXd truth;        // [T, K] (NaN rows: missing marks)
  Eigen::MatrixXd estimate;     // [T, K]
};

struct Evaluation {
  InversionScores pooled;
  int frames = 0;
  std::vector<UtteranceEvaluation> utterances;
};

// `test` must have been loaded with the model's MFCC options and head reference.
Result<Evaluation> evaluate(const Model& model, const LoadedCorpus& test, const EvaluationOptions& options);

}  // namespace avhmm::pipeline
