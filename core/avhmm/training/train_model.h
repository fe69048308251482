// Stage 1 of the paper from corpus features: the complete avhmm Model (front end,
// normalisation, visual basis, FAP mapping, AV-HMM trained by Baum-Welch). Split in two so
// a sweep over N, M, tc reuses what does not depend on them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_mapping.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/feature_projection.h"
#include "avhmm/frontend/normalization.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/model/model.h"
#include "avhmm/training/training_data.h"

namespace avhmm {

// What stays the same across HMM configurations: the data, the visual basis, the MFCC
// normalisation, and every utterance's visual coefficients.
struct PreparedTraining {
  CorpusFeatures corpus;
  MfccOptions mfcc;
  VisualBasis basis;
  VisualBasisReport basis_report;
  FeatureNormalization normalization;   // of the MFCC frames [C]
  std::vector<Eigen::MatrixXd> visual;  // per utterance [T_v, K]
  std::optional<FapMapping> fap;        // when the corpus's marks carry lip feature points
  std::string fap_note;                 // why there is no mapping, or which FAPU was assumed
};

Result<PreparedTraining> prepare_training(CorpusFeatures corpus, const MfccOptions& mfcc,
                                          const VisualBasisOptions& basis_options);

struct HmmConfiguration {
  int states = 4;
  int mixtures = 2;
  CovarianceType covariance = CovarianceType::kFull;
  ContextWindow context = ContextWindow::symmetric(5);
  std::uint64_t seed = 1;
  int visual_deltas = 0;  // 1: the AV-HMM sees [o_vt; Δo_vt], 2: also ΔΔo_vt (AvHmm::visual_deltas)
  // Augmented copies on their clean twins' posteriors (hmm/twin_reestimation.h): how much one
  // copy's frames count against its twin's, and whether they get Gaussians of their own
  // (one per UtteranceFeatures::twin_group; M grows by the number of groups) or are
  // accumulated into the clean ones.
  double twin_weight = 1.0;
  bool twin_components = true;
  int audio_dims = 0;  // > 0: PCA of the stacked audio to this many dimensions (frontend/feature_projection.h)
};

// Trains the AV-HMM of one configuration and assembles the model. `options` carries the
// Baum-Welch settings (iterations, floors, parallel_for, progress). `date` (UTC, ISO 8601)
// goes into the provenance: the caller's clock, as the core has none.
Result<Model> train_model(const PreparedTraining& prepared, const HmmConfiguration& configuration,
                          const BaumWelchOptions& options, const std::string& corpus_name, const std::string& date,
                          TrainingReport* report = nullptr);

// The audio observations o_at [T, Da] of every utterance under a model's front end.
Result<std::vector<Eigen::MatrixXd>> audio_observations_of(const CorpusFeatures& corpus,
                                                           const FeatureNormalization& normalization, ContextWindow context,
                                                           const FeatureProjection* projection = nullptr);

const char* covariance_name(CovarianceType type);  // "full" | "diagonal"
Result<CovarianceType> parse_covariance(const std::string& name);

}  // namespace avhmm
