#include "avhmm/pipeline/evaluate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avhmm/fap/fap_mapping.h"
#include "avhmm/pipeline/audio_features.h"
#include "avhmm/visual/lip_opening.h"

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

namespace {

// x sampled at frames / from_rate → at frames / to_rate, linearly; NaN outside or next to a gap.
Eigen::VectorXd resample_linear(const Eigen::VectorXd& x, double from_rate, double to_rate, Eigen::Index frames) {
  Eigen::VectorXd out = Eigen::VectorXd::Constant(frames, std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index t = 0; t < frames; ++t) {
    const double pos = t / to_rate * from_rate;
    const Eigen::Index i = static_cast<Eigen::Index>(std::floor(pos + 1e-9));
    const double w = pos - i;
    if (i < 0 || i >= x.size()) continue;
    if (w <= 1e-9) {
      out(t) = x(i);
    } else if (i + 1 < x.size()) {
      out(t) = (1 - w) * x(i) + w * x(i + 1);
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> corpus_feature_points(const corpus::CorpusInfo& info) {
  std::vector<std::pair<std::string, std::string>> points;
  for (const auto& [mark, feature_point] : info.feature_points) points.emplace_back(feature_point, mark);
  return points.empty() ? known_feature_points(info.marks.names) : points;
}

}  // namespace

Result<LipOpeningMarks> corpus_lip_opening_marks(const corpus::CorpusInfo& info) {
  if (info.audio_only) return Status::Error(info.name + " is audio-only: --opening needs lip marks");
  auto marks = find_lip_opening_marks(info.marks, corpus_feature_points(info));
  if (!marks.ok()) return Status::Error("corpus " + info.name + ": " + marks.message());
  return marks;
}

Result<OpeningEvaluation> evaluate_opening(const Model& model, const LoadedCorpus& test, const EvaluationOptions& options) {
  std::vector<std::pair<std::string, std::string>> model_points;
  if (model.fap) {
    for (const FeaturePointMark& p : model.fap->points) model_points.emplace_back(p.feature_point, p.mark);
  } else {
    model_points = known_feature_points(model.basis.marks.names);
  }
  auto estimated_marks = find_lip_opening_marks(model.basis.marks, model_points);
  if (!estimated_marks.ok()) return Status::Error("model: " + estimated_marks.message());
  auto measured_marks = corpus_lip_opening_marks(test.info);
  if (!measured_marks.ok()) return measured_marks.status();
  auto conditional = make_conditional_model(model.av);
  if (!conditional.ok()) return conditional.status();
  EvaluationOptions tracks = options;
  tracks.compute_faps = false;  // the opening comes from the faces
  OpeningEvaluation out;
  out.measured_inner = measured_marks->inner;
  out.estimated_inner = estimated_marks->inner;
  for (const LoadedUtterance& u : test.utterances) {
    UtteranceOpening e;
    e.id = u.id;
    auto track = lip_sync_offline(model, *conditional, u.mfcc, tracks);
    if (!track.ok()) return Status::Error("utterance " + u.id + ": " + track.message());
    const Eigen::Index frames = track->visual.rows();
    e.estimated = lip_opening(model.basis.marks, *estimated_marks, track->faces);
    e.measured = resample_linear(lip_opening(test.info.marks, *measured_marks, u.faces), test.info.frame_rate_hz,
                                 model.mfcc.frame_rate_hz, frames);
    e.level = u.level.head(frames);
    out.utterances.push_back(std::move(e));
  }
  const Status scored = score_opening(&out, 0);
  if (!scored.ok()) return Status::Error("corpus " + test.info.name + ": " + scored.message());
  return out;
}

Status score_opening(OpeningEvaluation* evaluation, int offset_frames) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  OpeningEvaluation& out = *evaluation;
  out.mean_r = out.mean_level_r = 0;
  out.scored = 0;
  for (UtteranceOpening& e : out.utterances) {
    const Eigen::Index frames = e.measured.size();
    // Audio-side tracks at t + k against the measured opening at t, over the frames both have.
    const Eigen::Index k = offset_frames, begin = std::max<Eigen::Index>(0, -k),
                       end = std::min<Eigen::Index>(frames, frames - k), n = std::max<Eigen::Index>(0, end - begin);
    const Eigen::VectorXd measured = e.measured.segment(begin, n);
    const Eigen::VectorXd estimated = e.estimated.segment(begin + k, n), level = e.level.segment(begin + k, n);
    e.frames = 0;
    for (Eigen::Index t = 0; t < n; ++t) e.frames += std::isfinite(measured(t)) ? 1 : 0;
    auto r = pearson_correlation(estimated, measured);
    auto level_r = pearson_correlation(level, measured);
    e.r = r.ok() ? *r : nan;
    e.level_r = level_r.ok() ? *level_r : nan;
    if (r.ok() && level_r.ok()) {
      out.mean_r += e.r;
      out.mean_level_r += e.level_r;
      ++out.scored;
    }
  }
  if (out.scored == 0) return Status::Error("no utterance could be scored (still mouths?)");
  out.mean_r /= out.scored;
  out.mean_level_r /= out.scored;
  return Status::Ok();
}

}  // namespace avhmm::pipeline
