// The oracle for the factorised inversion: eq. (7) of Terissi & Gómez 2008 implemented
// literally on the joint Gaussians — joint log densities of [o_at; o'_vt] from the full
// D×D covariances, Φ = Σ^-1 partitioned into Φ^v and Φ^va — with nothing precomputed.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm::test {

struct LiteralInversion {
  Eigen::MatrixXd visual;                // [T, K]
  std::vector<double> log_likelihoods;   // log P(O_a, O'_v) before each update and at the end
};

// Runs exactly `iterations` EM updates from `initial_visual` [T, K].
LiteralInversion invert_literally(const AvHmm& model, const Eigen::MatrixXd& audio,
                                  const Eigen::MatrixXd& initial_visual, int iterations);

}  // namespace avhmm::test
