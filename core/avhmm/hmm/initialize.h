// The initial model of Baum-Welch: k-means over all frames, the same recipe as the peers'
// hmm_common.make_init (so that our models and theirs start alike), deterministic for a seed
// on every platform (avhmm::Random, not std:: distributions).
//
//   1. k-means (k-means++ seeding, Lloyd iterations) of every frame into N clusters: the states;
//   2. within each state, k-means into M clusters: the mixtures (a state with fewer than M
//      frames uses all frames);
//   3. per mixture: mean, ML covariance + regularization·I (diagonal: variances +
//      regularization), weight = the cluster's share of the state's frames (a cluster with
//      fewer than 2 frames takes the whole state's statistics);
//   4. π and A uniform (1/N): ergodic, as the paper's model.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

struct InitializationOptions {
  int kmeans_iterations = 50;    // Lloyd iterations at most (stops earlier when stable)
  double regularization = 1e-3;  // added to every initial variance (data units), as make_init's reg
};

// Cluster centres [k, D] of the rows of X [T, D]; assignment [T] (each in [0, k)).
struct KMeansResult {
  Eigen::MatrixXd centers;
  std::vector<int> assignment;
};
// k-means++ seeding and Lloyd iterations; an emptied cluster is re-seeded at the frame
// farthest from its centre. Requires 1 <= k <= T.
KMeansResult kmeans(const Eigen::Ref<const Eigen::MatrixXd>& X, int k, std::uint64_t seed, int max_iterations);

// Fails when there are no frames, dimensions differ, a value is not finite, or N, M < 1.
Result<GmmHmm> initialize_model(const std::vector<Eigen::MatrixXd>& sequences, int num_states,
                                int num_mixtures, CovarianceType type, std::uint64_t seed,
                                const InitializationOptions& options = {});

}  // namespace avhmm
