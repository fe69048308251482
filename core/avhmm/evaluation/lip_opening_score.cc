#include "avhmm/evaluation/lip_opening_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "avhmm/fap/fap_mapping.h"
#include "avhmm/inversion/metrics.h"

namespace avhmm {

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

// (MPEG-4 FP, mark) pairs of a model's marks: its FAP mapping's, else the names avhmm knows.
std::vector<std::pair<std::string, std::string>> model_feature_points(const Model& model) {
  if (!model.fap) return known_feature_points(model.basis.marks.names);
  std::vector<std::pair<std::string, std::string>> points;
  for (const FeaturePointMark& p : model.fap->points) points.emplace_back(p.feature_point, p.mark);
  return points;
}

}  // namespace

Result<LipOpeningMarks> corpus_lip_opening_marks(const std::string& corpus_name, const CorpusLayout& layout) {
  if (layout.audio_only) return Status::Error("corpus " + corpus_name + " is audio-only: the lip opening needs lip marks");
  std::vector<std::pair<std::string, std::string>> points;
  for (const auto& [mark, feature_point] : layout.feature_points) points.emplace_back(feature_point, mark);
  if (points.empty()) points = known_feature_points(layout.marks.names);
  auto marks = find_lip_opening_marks(layout.marks, points);
  if (!marks.ok()) return Status::Error("corpus " + corpus_name + ": " + marks.message());
  return marks;
}

const HeadReference* lip_opening_head_reference(const Model& model, const CorpusLayout& layout) {
  const bool same_marks = layout.marks.names == model.basis.marks.names && layout.marks.dim == model.basis.marks.dim;
  return same_marks ? &model.basis.head : nullptr;
}

Result<LipOpeningScore> score_lip_opening(const Model& model, const CorpusFeatures& test,
                                          const LipOpeningScoreOptions& options) {
  auto measured_marks = corpus_lip_opening_marks(test.name, test.layout);
  if (!measured_marks.ok()) return measured_marks.status();
  auto estimated_marks = find_lip_opening_marks(model.basis.marks, model_feature_points(model));
  if (!estimated_marks.ok()) return Status::Error("model: " + estimated_marks.message());
  auto conditional = make_conditional_model(model.av);
  if (!conditional.ok()) return conditional.status();
  OfflineLipSyncOptions tracks = options.inversion;
  tracks.compute_faps = false;  // the opening comes from the faces
  LipOpeningScore out;
  out.measured_inner = measured_marks->inner;
  out.estimated_inner = estimated_marks->inner;
  for (const UtteranceFeatures& u : test.utterances) {
    UtteranceLipOpening e;
    e.id = u.id;
    auto track = lip_sync_offline(model, *conditional, u.mfcc, tracks);
    if (!track.ok()) return Status::Error("utterance " + u.id + ": " + track.message());
    const Eigen::Index frames = track->visual.rows();
    e.estimated = lip_opening(model.basis.marks, *estimated_marks, track->faces);
    e.measured = resample_linear(lip_opening(test.layout.marks, *measured_marks, u.faces), test.layout.frame_rate_hz,
                                 model.mfcc.frame_rate_hz, frames);
    e.level = u.level.head(frames);
    out.utterances.push_back(std::move(e));
  }
  const Status scored = rescore_lip_opening(&out, 0);
  if (!scored.ok()) return Status::Error("corpus " + test.name + ": " + scored.message());
  return out;
}

Status rescore_lip_opening(LipOpeningScore* score, int offset_frames) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LipOpeningScore& out = *score;
  out.mean_r = out.mean_level_r = 0;
  out.scored = 0;
  for (UtteranceLipOpening& e : out.utterances) {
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

}  // namespace avhmm
