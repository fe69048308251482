#include "avhmm/training/train_model.h"

#include <algorithm>

#include "avhmm/hmm/initialize.h"
#include "avhmm/hmm/twin_reestimation.h"
#include "avhmm/inversion/trajectory.h"
#include "avhmm/pipeline/audio_features.h"
#include "avhmm/version.h"

namespace avhmm {
namespace {

// The FAP mapping of a corpus whose marks name lip feature points (the layout's
// feature_points, else the names avhmm knows). Coordinates: 2-D corpora are image axes
// (x right, y down), 3-D ones already in the MPEG-4 frame.
Result<FapMapping> corpus_fap_mapping(const CorpusLayout& layout, const VisualBasis& basis) {
  std::vector<std::pair<std::string, std::string>> points;
  for (const auto& [mark, feature_point] : layout.feature_points) points.emplace_back(feature_point, mark);
  if (points.empty()) points = known_feature_points(basis.marks.names);
  if (points.empty()) return Status::Error("no mark of the corpus is a known MPEG-4 feature point");
  const AxisMap axes = basis.marks.dim == 2 ? AxisMap::image() : AxisMap::mpeg4(basis.marks.dim);
  // A corpus may name feature points no FAP uses (e.g. the nose tip 9.3): leave them out.
  while (true) {
    auto mapping = make_fap_mapping(basis.marks.names, basis.marks.dim, axes, points, basis.neutral);
    if (mapping.ok() || points.empty()) return mapping;
    const std::string& message = mapping.message();
    const auto unknown = std::find_if(points.begin(), points.end(), [&](const auto& p) {
      return message.find("unknown MPEG-4 feature point \"" + p.first + "\"") != std::string::npos;
    });
    if (unknown == points.end()) return mapping;
    points.erase(unknown);
  }
}

}  // namespace

const char* covariance_name(CovarianceType type) { return type == CovarianceType::kFull ? "full" : "diagonal"; }

Result<CovarianceType> parse_covariance(const std::string& name) {
  if (name == "full") return CovarianceType::kFull;
  if (name == "diagonal" || name == "diag") return CovarianceType::kDiagonal;
  return Status::Error("unknown covariance '" + name + "', expected full or diagonal");
}

Result<PreparedTraining> prepare_training(CorpusFeatures corpus, const MfccOptions& mfcc,
                                          const VisualBasisOptions& basis_options) {
  if (corpus.layout.audio_only) return Status::Error(corpus.name + " is audio-only: stage 1 needs marks");
  if (corpus.utterances.empty()) return Status::Error(corpus.name + ": no utterances to train on");
  PreparedTraining out;
  out.mfcc = mfcc;
  Eigen::VectorXd mean_neutral = Eigen::VectorXd::Zero(corpus.utterances.front().neutral.size());
  for (const UtteranceFeatures& u : corpus.utterances) mean_neutral += u.neutral;
  mean_neutral /= static_cast<double>(corpus.utterances.size());
  auto basis = build_visual_basis(corpus.layout.marks, corpus.head, mean_neutral, deformations(corpus), basis_options,
                                  &out.basis_report);
  if (!basis.ok()) return basis.status();
  out.basis = std::move(basis).value();
  std::vector<Eigen::MatrixXd> mfcc_frames;  // of the clean utterances: the copies' twins set the statistics
  for (const UtteranceFeatures& u : corpus.utterances) {
    if (u.twin_of < 0) mfcc_frames.push_back(u.mfcc);
    auto visual = visual_coefficients(out.basis, u);
    if (!visual.ok()) return Status::Error("utterance " + u.id + ": " + visual.message());
    out.visual.push_back(std::move(visual).value());
  }
  auto normalization = estimate_normalization(mfcc_frames);
  if (!normalization.ok()) return normalization.status();
  out.normalization = std::move(normalization).value();
  auto fap = corpus_fap_mapping(corpus.layout, out.basis);
  if (fap.ok()) {
    out.fap = std::move(fap).value();
  } else {
    out.fap_note = fap.message();
  }
  out.corpus = std::move(corpus);
  return out;
}

Result<std::vector<Eigen::MatrixXd>> audio_observations_of(const CorpusFeatures& corpus,
                                                           const FeatureNormalization& normalization, ContextWindow context,
                                                           const FeatureProjection* projection) {
  std::vector<Eigen::MatrixXd> out;
  for (const UtteranceFeatures& u : corpus.utterances) {
    auto observations = audio_observations(u.mfcc, &normalization, context, projection);
    if (!observations.ok()) return Status::Error("utterance " + u.id + ": " + observations.message());
    out.push_back(std::move(observations).value());
  }
  return out;
}

Result<Model> train_model(const PreparedTraining& prepared, const HmmConfiguration& configuration,
                          const BaumWelchOptions& options, const std::string& corpus_name, const std::string& date,
                          TrainingReport* report) {
  auto audio = audio_observations_of(prepared.corpus, prepared.normalization, configuration.context);
  if (!audio.ok()) return audio.status();
  std::optional<FeatureProjection> projection;
  if (configuration.audio_dims > 0) {
    auto pca = estimate_pca_projection(*audio, configuration.audio_dims);
    if (!pca.ok()) return pca.status();
    for (Eigen::MatrixXd& a : *audio) {
      auto projected = apply_projection(*pca, a);
      if (!projected.ok()) return projected.status();
      a = std::move(projected).value();
    }
    projection = std::move(pca).value();
  }
  std::vector<std::string> ids;
  for (const UtteranceFeatures& u : prepared.corpus.utterances) ids.push_back(u.id);
  std::vector<Eigen::MatrixXd> with_deltas;
  if (configuration.visual_deltas > 0) {
    if (configuration.visual_deltas > kMaxVisualDeltas)
      return Status::Error("visual deltas " + std::to_string(configuration.visual_deltas) + ", expected 0.." +
                           std::to_string(kMaxVisualDeltas));
    for (const Eigen::MatrixXd& v : prepared.visual) {
      Eigen::MatrixXd observations((1 + configuration.visual_deltas) * v.cols(), v.rows());
      append_visual_deltas(v.transpose(), configuration.visual_deltas, observations);
      with_deltas.push_back(observations.transpose());
    }
  }
  std::vector<int> utterance_of;
  auto sequences =
      joint_sequences(*audio, configuration.visual_deltas > 0 ? with_deltas : prepared.visual, ids, 2, &utterance_of);
  if (!sequences.ok()) return sequences.status();
  // Copies trained on their clean twins' posteriors stay out of Baum-Welch and come in by
  // one re-estimation at the end (hmm/twin_reestimation.h). A copy has its twin's faces, so
  // the same missing frames cut both into the same pieces: piece k of a copy is the twin of
  // piece k of its clean utterance.
  const std::vector<UtteranceFeatures>& utterances = prepared.corpus.utterances;
  std::vector<int> first_piece(utterances.size(), -1), twin_of, twin_group;
  std::vector<Eigen::MatrixXd> clean;
  for (size_t i = 0; i < sequences->size(); ++i) {
    const int u = utterance_of[i];
    if (first_piece[static_cast<size_t>(u)] < 0) first_piece[static_cast<size_t>(u)] = static_cast<int>(i);
    const int twin = utterances[static_cast<size_t>(u)].twin_of;
    twin_group.push_back(utterances[static_cast<size_t>(u)].twin_group);
    if (twin < 0) {
      twin_of.push_back(-1);
      clean.push_back((*sequences)[i]);
      continue;
    }
    const int piece = static_cast<int>(i) - first_piece[static_cast<size_t>(u)];
    const int twin_first = first_piece[static_cast<size_t>(twin)];
    if (twin_first < 0 || twin_first + piece >= static_cast<int>(sequences->size()) ||
        utterance_of[static_cast<size_t>(twin_first + piece)] != twin)
      return Status::Error("utterance " + utterances[static_cast<size_t>(u)].id + ": its frames do not match its clean twin " +
                           utterances[static_cast<size_t>(twin)].id + "'s");
    twin_of.push_back(twin_first + piece);
  }
  const bool has_twins = clean.size() < sequences->size();
  auto hmm = initialize_model(has_twins ? clean : *sequences, configuration.states, configuration.mixtures,
                              configuration.covariance, configuration.seed);
  if (!hmm.ok()) return hmm.status();
  auto trained = baum_welch(has_twins ? clean : *sequences, options, &hmm.value());
  if (!trained.ok()) return trained.status();
  if (has_twins) {
    auto twins = configuration.twin_components
                     ? add_condition_components(*sequences, twin_of, twin_group, configuration.twin_weight, options, &hmm.value())
                     : reestimate_with_twins(*sequences, twin_of, configuration.twin_weight, options, &hmm.value());
    if (!twins.ok()) return twins.status();
  }
  if (report) *report = *trained;

  Model model;
  model.mfcc = prepared.mfcc;
  model.context = configuration.context;
  model.normalization = prepared.normalization;
  model.projection = std::move(projection);
  model.basis = prepared.basis;
  model.fap = prepared.fap;
  model.av.hmm = std::move(hmm).value();
  model.av.audio_dim = static_cast<int>(audio->front().cols());
  model.av.visual_deltas = configuration.visual_deltas;
  model.provenance.corpus = corpus_name;
  model.provenance.seed = configuration.seed;
  model.provenance.iterations = static_cast<int>(trained->iterations.size());
  model.provenance.final_log_likelihood = trained->final_log_likelihood;
  model.provenance.tool_version = std::string("avhmm ") + kVersion;
  model.provenance.date = date;
  AVHMM_RETURN_IF_ERROR(validate_model(model));
  return model;
}

}  // namespace avhmm
