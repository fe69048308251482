// Feature normalisation: per-dimension mean and standard deviation estimated on training
// sequences and stored with the model, applied frame by frame as (x − mean) / stddev.
// For live input an optional running mean follows the microphone's channel (cepstral mean
// normalisation) while keeping the model's standard deviations.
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

  int dim() const { return static_cast<int>(mean.size()); }
};

// Pooled statistics of all frames of all sequences (each [T_i, D]), accumulated in double
// around a first-frame shift for accuracy. Standard deviations (ML, divisor ΣT_i) are
// floored at min_stddev so a constant dimension does not divide by zero. Fails on no
// frames, mismatched widths, non-finite entries and min_stddev <= 0.
Result<FeatureNormalization> estimate_normalization(const std::vector<Eigen::MatrixXd>& sequences,
                                                    double min_stddev = 1e-6);

// Checks sizes (both [D], D > 0) and that every stddev is finite and > 0.
Status validate(const FeatureNormalization& norm);

// In place: x[t, d] = (x[t, d] − mean[d]) / stddev[d] for every row of x [T, D].
Status apply_normalization(const FeatureNormalization& norm, Eigen::Ref<Eigen::MatrixXd> x);
// One frame [D], in place (a separate name: Ref<MatrixXd> would also bind a vector).
Status normalize_frame(const FeatureNormalization& norm, Eigen::Ref<Eigen::VectorXd> frame);

// Live-input mode: the mean is an exponential moving average that starts at norm.mean,
//   m_t = m_{t−1} + α (x_t − m_{t−1}),  α = 1 / time_constant_frames,
// updated with each frame before it is normalised; the divisor stays norm.stddev.
class RunningNormalizer {
 public:
  // time_constant_frames >= 1 (e.g. 300 = 10 s at 30 fps).
  static Result<RunningNormalizer> Create(const FeatureNormalization& norm, double time_constant_frames);

  // frame [D] in place. Fails on a wrong size or non-finite entries (state unchanged).
  Status apply(Eigen::Ref<Eigen::VectorXd> frame);
  // Back to the model's mean.
  void reset();
  const Eigen::VectorXd& current_mean() const { return mean_; }

 private:
  RunningNormalizer(FeatureNormalization norm, double alpha);
  FeatureNormalization norm_;
  Eigen::VectorXd mean_;
  double alpha_ = 0;
};

}  // namespace avhmm
