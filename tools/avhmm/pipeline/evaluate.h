// Scoring a model on held-out audio-visual data, as the paper does: estimate every test
// utterance's visual track from its audio alone, compare with the track fitted to its
// marks, and report AMSE ε and ACC ρ (eqs. 11, 12) pooled over all test frames — the
// paper's headline figures — and per utterance (each normalised by its own σ; not
// comparable to the pooled ones, see ../shared/method.md).
#pragma once

#include <string>
#include <vector>

#include "avhmm/inversion/baselines.h"
#include "avhmm/inversion/metrics.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "avhmm/model/model.h"
#include "avhmm/pipeline/dataset.h"

namespace avhmm::pipeline {

struct EvaluationOptions {
  InversionMethod method = InversionMethod::kHmmi;
  InversionOptions em;     // batch inversion
  bool streaming = false;  // fixed-lag streaming inversion (hmmi only)
  StreamingInversionOptions stream;  // its own EM options: stream.em
};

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

// The estimated visual track [T_a, K] of one utterance's MFCC frames under `model`.
Result<Eigen::MatrixXd> estimate_track(const Model& model, const ConditionalModel& conditional,
                                       const Eigen::MatrixXd& mfcc, const EvaluationOptions& options);

// `test` must have been loaded with the model's MFCC options and head reference.
Result<Evaluation> evaluate(const Model& model, const LoadedCorpus& test, const EvaluationOptions& options);

}  // namespace avhmm::pipeline
