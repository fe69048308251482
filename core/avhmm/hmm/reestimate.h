// The M-step of Baum-Welch: sufficient statistics → new parameters, with the variance
// floor, the ridge for full covariances, the weight floor and dead-mixture handling
// (Rabiner 1989, eqs. 40a-c and 52-54). Used by baum_welch() and audio adaptation.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

// Expected counts of one E-step over all sequences. First and second moments are about
// `center` (the data mean), which keeps E[ooᵀ] - μμᵀ from cancelling when |μ| ≫ σ.
struct SufficientStatistics {
  Eigen::VectorXd initial;                  // Σ_s γ_0 [N]
  Eigen::MatrixXd transitions;              // Σ_s Σ_t ξ_t [N, N]
  Eigen::VectorXd occupancy;                // Σ_t γ_t(k) [N*M]
  Eigen::VectorXd center;                   // c [D]
  Eigen::MatrixXd first;                    // Σ_t γ_t(k) (o_t - c) [N*M, D]
  std::vector<Eigen::MatrixXd> second;      // full: Σ_t γ_t(k) (o_t - c)(o_t - c)ᵀ [N*M] of [D, D], lower triangle
  Eigen::MatrixXd second_diagonal;          // diagonal: Σ_t γ_t(k) (o_t - c)² [N*M, D]
  int num_sequences = 0;
};

// Updates the parameters selected by options.update in *model from stats; counts every
// floor, repair and dead mixture / state into *counts. global_variance [D]: the data's
// per-dimension variance, the scale of options.variance_floor.
void reestimate(const SufficientStatistics& stats, const Eigen::VectorXd& global_variance,
                const BaumWelchOptions& options, GmmHmm* model, IterationReport* counts);

}  // namespace avhmm
