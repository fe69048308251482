// The Gaussian-mixture HMM value type shared by training, adaptation, inversion and the
// model file. An AV-HMM is a GmmHmm over o_t = [o_at; o_vt] plus the split point.
//
// Shapes: N states, M mixtures per state, D dimensions; component (j, m) is row j*M + m.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

enum class CovarianceType {
  kFull,      // each Σ_jm a full symmetric positive-definite D×D matrix
  kDiagonal,  // each Σ_jm diagonal; stored D×D with zero off-diagonal entries
};

struct GmmHmm {
  CovarianceType covariance_type = CovarianceType::kFull;
  Eigen::VectorXd initial;                 // π [N], sums to 1
  Eigen::MatrixXd transition;              // A [N, N], rows sum to 1
  Eigen::MatrixXd weights;                 // c [N, M], rows sum to 1
  Eigen::MatrixXd means;                   // μ [N*M, D]
  std::vector<Eigen::MatrixXd> covariances;  // Σ [N*M] of [D, D]

  int num_states() const { return static_cast<int>(initial.size()); }
  int num_mixtures() const { return static_cast<int>(weights.cols()); }
  int num_components() const { return static_cast<int>(means.rows()); }
  int dim() const { return static_cast<int>(means.cols()); }
  int component(int state, int mixture) const { return state * num_mixtures() + mixture; }
};

// A joint audio-visual HMM: dimensions [0, audio_dim) are audio, [audio_dim, D) visual.
struct AvHmm {
  GmmHmm hmm;
  int audio_dim = 0;
  // 0: the visual block is the track o_vt [K]; 1: [o_vt; Δo_vt] [2K]; 2: [o_vt; Δo_vt; ΔΔo_vt]
  // [3K] (inversion/trajectory.h has the windows). Inversion then estimates the whole track
  // under that constraint (maximum-likelihood parameter generation).
  int visual_deltas = 0;
  int visual_dim() const { return hmm.dim() - audio_dim; }
  // K, the dimension of the estimated track (the visual basis's coefficients).
  int track_dim() const { return visual_dim() / (1 + visual_deltas); }
};

}  // namespace avhmm
