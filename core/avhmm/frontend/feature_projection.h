// A linear projection of the stacked audio observations to fewer dimensions, applied after
// normalisation and context stacking:
//   o'_t = P (o_t − μ),   P [Dp, Da] (rows: the leading principal axes of the training
//                         frames, by decreasing variance), μ [Da] (their mean)
// Stacked frames are highly correlated (±tc neighbours of the same cepstra); keeping the
// Dp directions of largest variance gives the AV-HMM's Gaussians far fewer parameters,
// which generalise better to voices the model never heard, and cheaper inversion (the
// audio terms cost O(Da²) per component and frame). The splice + PCA/LDA front end of
// Kaldi-style acoustic models, used here without labels.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct FeatureProjection {
  Eigen::VectorXd mean;    // μ [Da]
  Eigen::MatrixXd matrix;  // P [Dp, Da], orthonormal rows

  int input_dim() const { return static_cast<int>(matrix.cols()); }
  int output_dim() const { return static_cast<int>(matrix.rows()); }
};

// PCA of all frames of all sequences (each [T_i, Da]) keeping `dims` axes, 1 <= dims <= Da;
// each axis's sign is fixed (its largest-magnitude entry positive) so that the result does
// not depend on the eigensolver. Fails on no frames, mismatched widths, non-finite entries.
Result<FeatureProjection> estimate_pca_projection(const std::vector<Eigen::MatrixXd>& sequences, int dims);

// Shapes (mean [Da], matrix [Dp, Da], Dp >= 1) and finiteness.
Status validate(const FeatureProjection& projection);

// x [T, Da] → [T, Dp], row by row with project_frame (so a stream gives the same bits).
Result<Eigen::MatrixXd> apply_projection(const FeatureProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& x);
// One frame: out [Dp] = P (x − μ); scratch [Da] holds x − μ. Sizes are the caller's to get right.
void project_frame(const FeatureProjection& projection, const Eigen::Ref<const Eigen::VectorXd>& x,
                   Eigen::VectorXd& scratch, Eigen::Ref<Eigen::VectorXd> out);

}  // namespace avhmm
