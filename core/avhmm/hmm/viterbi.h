// Viterbi decoding: the most likely state sequence and its log-probability (Rabiner 1989,
// eqs. 32-35), in the log domain. Used for the state-mean baseline and segmentations.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

struct ViterbiPath {
  std::vector<int> states;     // q*_t [T], each in [0, N)
  double log_probability = 0;  // log P(O, Q* | λ)
};

// From per-frame state log-likelihoods log b_j(o_t) [T, N], π [N] and A [N, N]. Ties go to
// the lowest state index. Fails on mismatched shapes, T = 0, NaN, or no possible path.
Result<ViterbiPath> viterbi(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                            const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition);

// The same for frames X [T, D] under a model.
Result<ViterbiPath> viterbi(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& X);

}  // namespace avhmm
