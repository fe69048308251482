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
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/visual/lip_opening.h"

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

// The lip-opening score (visual/lip_opening.h), which compares a model with any corpus that
// has lip midpoints, whatever its marks, speakers or frame rate. Per utterance: Pearson r
// between the opening of the estimated face f_0 + U o and the measured opening resampled
// (linearly) to the model's frame times, and beside it r between the level meter (log RMS
// energy, 25 ms) and the measured opening on the same frames.
struct UtteranceOpening {
  std::string id;
  int frames = 0;            // frames with a measured opening
  double r = 0, level_r = 0;  // NaN when unscored (a still mouth or too few frames)
  Eigen::VectorXd measured, estimated, level;  // [T_a] at the model's frame times (NaN: none)
};

struct OpeningEvaluation {
  bool measured_inner = true;  // false: the corpus has only outer-lip midpoints
  bool estimated_inner = true;
  double mean_r = 0, mean_level_r = 0;  // over the scored utterances
  int scored = 0;
  std::vector<UtteranceOpening> utterances;
};

// The lip midpoints of a corpus's marks (its feature_points, else the names avhmm knows);
// fails naming what is missing. Cheap: callers check a corpus with it before loading it.
Result<LipOpeningMarks> corpus_lip_opening_marks(const corpus::CorpusInfo& info);

// `test` loaded with the model's MFCC options (any head reference). Fails naming what is
// missing when the model's or the corpus's marks have no lip midpoints.
Result<OpeningEvaluation> evaluate_opening(const Model& model, const LoadedCorpus& test, const EvaluationOptions& options);

// Rescores `evaluation` (r, level_r, frames, the means) at an A/V offset of k frames: the
// estimated and level tracks at t + k against the measured opening at t, over the frames
// both have. k > 0 is a recording whose sound comes k frames after the lips that made it
// (a delayed sound track); the level meter's r peaks there whatever the model, so a scan
// over k is a model-free check of a corpus's sync. Fails when no utterance can be scored.
Status score_opening(OpeningEvaluation* evaluation, int offset_frames);

}  // namespace avhmm::pipeline
