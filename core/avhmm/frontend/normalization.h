// Feature normalisation: per-dimension mean and standard deviation estimated on training
// sequences and stored with the model, applied frame by frame as (x − mean) / stddev.
//
// Adaptive normalisation follows the input's speaker and channel (cepstral mean and
// variance normalisation, CMVN) causally, so that the live engine and batch inversion see
// the same numbers and training sees what inversion will. Frame t is normalised with a MAP
// running estimate that starts from the stored statistics, weighted as n0 frames, and
// forgets with time constant τ once n0 + t + 1 exceeds it:
//   w_t = 1 / min(n0 + t + 1, τ)
//   m_t = m_{t−1} + w_t (x_t − m_{t−1}),                     m_{−1} = mean
//   v_t = v_{t−1} + w_t ((x_t − m_t)² − v_{t−1}),             v_{−1} = stddev²   (adapt_variance)
//   x'_t = (x_t − m_t) / sqrt(max(v_t, (0.1 stddev)²))        (else / stddev)
// So the first frames of an unheard voice are normalised mostly by the training speaker's
// statistics, and from about n0 frames on mostly by its own.
//
// Works on any feature matrix [T, D]: MFCC frames (D = C) or context-stacked ones.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct FeatureNormalization {
  Eigen::VectorXd mean;    // [D]
  Eigen::VectorXd stddev;  // [D], > 0
  // Adaptation (above): off when adapt_time_constant_frames == 0 (every model before it).
  double adapt_prior_frames = 0;          // n0 >= 0
  double adapt_time_constant_frames = 0;  // τ >= 1, or 0: the stored statistics for all input
  bool adapt_variance = false;

  int dim() const { return static_cast<int>(mean.size()); }
  bool adaptive() const { return adapt_time_constant_frames > 0; }
};

// Pooled statistics of all frames of all sequences (each [T_i, D]), accumulated in double
// around a first-frame shift for accuracy. Standard deviations (ML, divisor ΣT_i) are
// floored at min_stddev so a constant dimension does not divide by zero. Fails on no
// frames, mismatched widths, non-finite entries and min_stddev <= 0.
Result<FeatureNormalization> estimate_normalization(const std::vector<Eigen::MatrixXd>& sequences,
                                                    double min_stddev = 1e-6);

// Checks sizes (both [D], D > 0), that every stddev is finite and > 0, and the adaptation
// parameters (n0 >= 0 finite; τ = 0 or τ >= 1 finite).
Status validate(const FeatureNormalization& norm);

// In place, every row of x [T, D] as one signal from its start: (x − mean) / stddev, or the
// adaptive recursion above when norm.adaptive().
Status apply_normalization(const FeatureNormalization& norm, Eigen::Ref<Eigen::MatrixXd> x);

// Frame by frame, for streams: the same numbers as apply_normalization on the rows so far.
class RunningNormalizer {
 public:
  static Result<RunningNormalizer> Create(const FeatureNormalization& norm);

  // frame [D] in place. Fails on a wrong size or non-finite entries (state unchanged).
  Status apply(Eigen::Ref<Eigen::VectorXd> frame);
  // Back to the stored statistics: the next frame is frame 0 of a new signal.
  void reset();
  const Eigen::VectorXd& current_mean() const { return mean_; }
  const Eigen::VectorXd& current_variance() const { return variance_; }

 private:
  explicit RunningNormalizer(FeatureNormalization norm);
  FeatureNormalization norm_;
  Eigen::VectorXd mean_, variance_, min_variance_;
  double frames_ = 0;  // frames seen since reset
};

}  // namespace avhmm
