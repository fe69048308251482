// The paper's scores of an estimated visual track against the true one (Terissi & Gómez
// 2008, eqs. 11 and 12), per visual dimension k over T frames, then averaged over k:
//   AMSE ε = 1/(T·K) Σ_k (1/σ²_k) Σ_t (o'_tk − o_tk)²
//   ACC  ρ = 1/(T·K) Σ_t Σ_k (o_tk − μ_k)(o'_tk − μ'_k) / (σ_k σ'_k)
// μ, σ: mean and standard deviation (1/T normalisation) of the true track; μ', σ': of the
// estimate. Pool the frames of all test utterances into one call for the paper's figures;
// calling per utterance gives per-utterance figures, which are not comparable to them.
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

struct InversionScores {
  double amse = 0;  // ε
  double acc = 0;   // ρ
};

// truth, estimate: [T, K]. Fails on a shape mismatch, T < 2, non-finite values, or a
// dimension that is constant in the truth or the estimate (σ = 0 makes ε or ρ undefined).
Result<InversionScores> score_inversion(const Eigen::Ref<const Eigen::MatrixXd>& truth,
                                        const Eigen::Ref<const Eigen::MatrixXd>& estimate);

// Pearson correlation of two tracks over the frames where both are finite:
//   r = Σ (a − ā)(b − b̄) / sqrt(Σ (a − ā)² Σ (b − b̄)²)
// Fails on a length mismatch, fewer than 3 shared finite frames, or a constant track.
Result<double> pearson_correlation(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b);

}  // namespace avhmm
