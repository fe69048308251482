// From samples to the AV-HMM's audio observations o_at, in the one order every caller
// uses (training, batch inversion, the streaming engine):
//   MFCC a_t (frontend/mfcc.h) → normalise each cepstrum (model statistics) → map noisy →
//   clean frame by frame (frontend/feature_mapping.h), when the model has a mapping → stack t−P..t+F
//   → project (frontend/feature_projection.h), when the model has a projection.
// Normalising before stacking equals normalising the stacked vector with the statistics
// replicated, and keeps the statistics at C numbers instead of C·(P+F+1).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/feature_mapping.h"
#include "avhmm/frontend/feature_projection.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/frontend/normalization.h"

namespace avhmm {

// MFCC frames [T, C] of a signal at `sample_rate_hz`: the model's options with the rate
// replaced (band edges are in Hz, so features do not depend on the rate).
Result<Eigen::MatrixXd> mfcc_at_rate(const float* samples, size_t n, double sample_rate_hz, MfccOptions options);

// o_at [T, C·(P+F+1)] (or [T, Dp] projected) from MFCC frames [T, C]; `normalization` [C]
// `mapping` [C] and `projection` may be absent.
Result<Eigen::MatrixXd> audio_observations(Eigen::MatrixXd mfcc, const FeatureNormalization* normalization,
                                           ContextWindow context, const FeatureProjection* projection = nullptr,
                                           const FeatureMapping* mapping = nullptr);

// The same, streaming: push() blocks of samples, pop() observation frames as they become
// ready (look-ahead: the MFCC window's half plus F frames), finish() at the end.
class AudioObservationStream {
 public:
  static Result<AudioObservationStream> Create(MfccOptions options, double sample_rate_hz,
                                               std::optional<FeatureNormalization> normalization, ContextWindow context,
                                               std::optional<FeatureProjection> projection = std::nullopt,
                                               std::optional<FeatureMapping> mapping = std::nullopt);
  Status push(const float* samples, size_t n);
  Status finish();
  void reset();
  // Next observation frame into out [dim()]; false when none is ready.
  bool pop(Eigen::Ref<Eigen::VectorXd> out);
  int64_t next_frame() const { return context_.next_output_frame(); }
  int dim() const { return projection_ ? projection_->output_dim() : context_.output_dim(); }
  // How far past its centre the audio must reach before frame t can be popped, in frames:
  // F frames of context plus the MFCC window's second half (the algorithmic latency of the
  // front end; divide by the frame rate for seconds).
  double lookahead_frames() const;
  // Input samples still needed before the next observation can pop at the earliest: those
  // the front end needs for its next MFCC frame (an observation is made only when one is).
  int64_t samples_to_next_frame() const { return mfcc_.samples_to_next_frame(); }

 private:
  AudioObservationStream(MfccStream mfcc, ContextStream context, std::optional<RunningNormalizer> normalizer,
                         std::optional<FeatureProjection> projection, std::optional<FeatureMapping> mapping)
      : mfcc_(std::move(mfcc)), context_(std::move(context)), normalizer_(std::move(normalizer)),
        projection_(std::move(projection)), mapping_(std::move(mapping)),
        mapping_log_norms_(mapping_ ? mapping_log_norms(*mapping_) : Eigen::VectorXd()),
        frame_(mfcc_.num_coefficients()), stacked_(context_.output_dim()), centred_(context_.output_dim()) {}
  Status drain_mfcc();

  MfccStream mfcc_;
  ContextStream context_;
  std::optional<RunningNormalizer> normalizer_;  // the same recursion as batch (normalization.h)
  std::optional<FeatureProjection> projection_;
  std::optional<FeatureMapping> mapping_;
  Eigen::VectorXd mapping_log_norms_;  // [K], mapping_log_norms(*mapping_)
  Eigen::VectorXd mapping_scratch_;    // [K]
  Eigen::VectorXd frame_;    // scratch [C]
  Eigen::VectorXd stacked_;  // scratch [C·(P+F+1)]
  Eigen::VectorXd centred_;  // scratch [C·(P+F+1)]
};

}  // namespace avhmm
