// Parallel features: the same speech heard clean and under acoustic conditions, through a
// model's front end (MFCC at the model's options, then its normalisation, each copy from its
// own start as at run time), frame t of one paired with frame t of the other (a resampled
// copy may have a frame less or more at the end; the pair is cut to the shorter). What the
// noisy → clean feature mapping (frontend/feature_mapping.h) is fitted on; the conditions
// keep the length of the signal, so the frames line up.
//
// Shapes: each pair [T_i, C], C the model's cepstra.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "avhmm/augment/condition.h"
#include "avhmm/common/result.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/frontend/normalization.h"

namespace avhmm {

struct ParallelFeatures {
  std::vector<Eigen::MatrixXd> noisy;  // one per (utterance, condition), clean ones included
  std::vector<Eigen::MatrixXd> clean;  // the clean twin of each
};

struct ParallelFeatureOptions {
  std::vector<ConditionRange> conditions;  // one copy of each utterance per range
  // One more copy of each utterance per rate, resampled (band-limited) to it: the 8 kHz input
  // a model's front end reads with its top filters at the floor (mfcc_options.h).
  std::vector<double> resampled_hz;
  bool include_clean = true;               // also the clean frames as their own twins
  std::uint64_t seed = 1;                  // noise, rooms and range draws
};

// `speech` [U] mono signals at sample_rate_hz; `normalization` (may be null) of the MFCC
// frames; `voices` for babble. progress(done, U) after each utterance, may be empty. Fails
// naming the utterance on a condition that cannot be applied or a front-end error.
Result<ParallelFeatures> parallel_features(const std::vector<std::vector<float>>& speech, double sample_rate_hz,
                                           const MfccOptions& mfcc, const FeatureNormalization* normalization,
                                           const ParallelFeatureOptions& options, const VoiceBank* voices = nullptr,
                                           const std::function<void(int, int)>& progress = {});

}  // namespace avhmm
