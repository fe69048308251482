#include "avhmm/pipeline/evaluate.h"

#include <algorithm>

namespace avhmm::pipeline {

Result<Evaluation> evaluate(const Model& model, const LoadedCorpus& test, const EvaluationOptions& options) {
  if (test.info.audio_only) return Status::Error(test.info.name + " is audio-only: evaluation needs marks");
  auto conditional = make_conditional_model(model.av);
  if (!conditional.ok()) return conditional.status();
  EvaluationOptions tracks = options;
  tracks.compute_faps = false;  // scores need the visual track only
  Evaluation out;
  std::vector<Eigen::RowVectorXd> pooled_truth, pooled_estimate;
  for (const LoadedUtterance& u : test.utterances) {
    UtteranceEvaluation e;
    e.id = u.id;
    auto track = lip_sync_offline(model, *conditional, u.mfcc, tracks);
    if (!track.ok()) return Status::Error("utterance " + u.id + ": " + track.message());
    const Eigen::MatrixXd& estimate = track->visual;
    auto truth = fit_coefficients(model.basis, u.faces, u.neutral);
    if (!truth.ok()) return Status::Error("utterance " + u.id + ": " + truth.message());
    const Eigen::Index frames = std::min(estimate.rows(), truth->rows());
    e.truth = truth->topRows(frames);
    e.estimate = estimate.topRows(frames);
    std::vector<Eigen::Index> rows;
    for (Eigen::Index t = 0; t < frames; ++t) {
      if (e.truth.row(t).allFinite()) rows.push_back(t);
    }
    Eigen::MatrixXd truth_rows(rows.size(), e.truth.cols()), estimate_rows(rows.size(), e.truth.cols());
    for (size_t i = 0; i < rows.size(); ++i) {
      truth_rows.row(i) = e.truth.row(rows[i]);
      estimate_rows.row(i) = e.estimate.row(rows[i]);
      pooled_truth.push_back(truth_rows.row(i));
      pooled_estimate.push_back(estimate_rows.row(i));
    }
    e.frames = static_cast<int>(rows.size());
    auto scores = score_inversion(truth_rows, estimate_rows);
    e.scored = scores.ok();
    if (scores.ok()) e.scores = *scores;
    out.utterances.push_back(std::move(e));
  }
  Eigen::MatrixXd all_truth(pooled_truth.size(), model.basis.num_components());
  Eigen::MatrixXd all_estimate(pooled_truth.size(), model.basis.num_components());
  for (size_t i = 0; i < pooled_truth.size(); ++i) {
    all_truth.row(i) = pooled_truth[i];
    all_estimate.row(i) = pooled_estimate[i];
  }
  auto pooled = score_inversion(all_truth, all_estimate);
  if (!pooled.ok()) return pooled.status();
  out.pooled = *pooled;
  out.frames = static_cast<int>(pooled_truth.size());
  return out;
}

}  // namespace avhmm::pipeline
