// Stage 1 of the paper as one function: a corpus → the complete avhmm Model (front end,
// normalisation, visual basis, FAP mapping, AV-HMM trained by Baum-Welch). Split in two so
// a sweep over N, M, tc reuses what does not depend on them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/model/model.h"
#include "avhmm/pipeline/dataset.h"

namespace avhmm::pipeline {

// What stays the same across HMM configurations: the data, the visual basis, the MFCC
// normalisation, and every utterance's visual coefficients.
struct PreparedTraining {
  LoadedCorpus corpus;
  MfccOptions mfcc;
  VisualBasis basis;
  VisualBasisReport basis_report;
  FeatureNormalization normalization;   // of the MFCC frames [C]
  std::vector<Eigen::MatrixXd> visual;  // per utterance [T_v, K]
  std::optional<FapMapping> fap;        // when the corpus's marks carry lip feature points
  std::string fap_note;                 // why there is no mapping, or which FAPU was assumed
};

Result<PreparedTraining> prepare_training(LoadedCorpus corpus, const MfccOptions& mfcc,
                                          const VisualBasisOptions& basis_options);

struct HmmConfiguration {
  int states = 4;
  int mixtures = 2;
  CovarianceType covariance = CovarianceType::kFull;
  ContextWindow context = ContextWindow::symmetric(5);
  std::uint64_t seed = 1;
  int audio_dims = 0;  // > 0: PCA of the stacked audio to this many dimensions (frontend/feature_projection.h)
};

// Trains the AV-HMM of one configuration and assembles the model. `options` carries the
// Baum-Welch settings (iterations, floors, parallel_for, progress).
Result<Model> train_model(const PreparedTraining& prepared, const HmmConfiguration& configuration,
                          const BaumWelchOptions& options, const std::string& corpus_name,
                          TrainingReport* report = nullptr);

// The audio observations o_at [T, Da] of every loaded utterance under a model's front end.
Result<std::vector<Eigen::MatrixXd>> audio_observations_of(const LoadedCorpus& corpus,
                                                           const FeatureNormalization& normalization, ContextWindow context,
                                                           const FeatureProjection* projection = nullptr);

const char* covariance_name(CovarianceType type);  // "full" | "diagonal"
Result<CovarianceType> parse_covariance(const std::string& name);

}  // namespace avhmm::pipeline
