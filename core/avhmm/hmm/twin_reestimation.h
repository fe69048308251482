// Multi-condition training that keeps each state's meaning: the statistics of a degraded
// copy of an utterance (noise, a room, a channel: training/train_corpus.h --augment) are
// accumulated on the state and mixture posteriors of its clean twin, as multi-condition
// ASR takes its alignments from the clean data (HTK's single-pass retraining). The states
// keep what they meant on clean speech; each Gaussian's audio part widens to what the
// conditions do to that sound, and its audio-visual covariance shrinks by what the
// conditions hide of the mouth, which is what the conditional mean E[o_v | o_a] of the
// inversion should do.
//
// One E-step on the clean sequences, then one M-step on their statistics plus the twins':
//   γ_t(j,m) = posterior of component (j,m) at frame t of clean sequence s (forward-backward)
//   occupancy_k = Σ_s Σ_t γ_t(k) (1 + w·n_s),   n_s = number of twins of s
//   first_k     = Σ_s Σ_t γ_t(k) [(o_st − c) + w Σ_{copies r of s} (o_rt − c)]
//   second_k    = the same with the outer products,
// initial and transition counts from the clean sequences alone (the twins share them).
// w = twin_weight (1: a copy counts as much as its clean twin). The mixture weights come
// out as a clean E-step would give them.
//
// Shapes: sequences [T_s, D] each; twin_of[s] = the clean sequence s is a copy of (same
// T), or −1 for a clean one.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

struct TwinReestimationReport {
  int clean_sequences = 0;
  int twin_sequences = 0;
  double clean_log_likelihood = 0;  // Σ log P(O_s | λ) over the clean sequences, before the M-step
  IterationReport counts;           // floors and repairs of the M-step
};

// Updates *model in place. options: the floors, ridge and dead-mixture policy of the
// M-step (its update flags are honoured). Fails when twin_of does not match sequences,
// names a twin of a twin or a sequence of another length, or the model is invalid.
Result<TwinReestimationReport> reestimate_with_twins(const std::vector<Eigen::MatrixXd>& sequences,
                                                     const std::vector<int>& twin_of, double twin_weight,
                                                     const BaumWelchOptions& options, GmmHmm* model);

// The other way to keep each state's meaning: the clean Gaussians stay as they are, and each
// state gets one more Gaussian per condition group, fitted to the copies of that group on
// the clean twins' state posteriors γ_t(j):
//   μ_{j,M+g}, Σ_{j,M+g} = the γ_t(j)-weighted mean and covariance of the group-g copies' frames
//   c'_{jm} = c_jm · O_j / (O_j + w Σ_g O_jg),  c'_{j,M+g} = w O_jg / (O_j + w Σ_g O_jg)
// with O_j = Σ γ_t(j) over the clean sequences and O_jg over group g's copies. So clean input
// is explained by the clean Gaussians as before, and input from a room or a crowd by the
// Gaussian that saw that condition in that state; M becomes M + G. twin_group[s] ∈ [0, G)
// for every copy (ignored for clean sequences). A group component with less than
// options.min_mixture_occupancy frames gets weight 0 (and its state's first Gaussian).
Result<TwinReestimationReport> add_condition_components(const std::vector<Eigen::MatrixXd>& sequences,
                                                        const std::vector<int>& twin_of,
                                                        const std::vector<int>& twin_group, double twin_weight,
                                                        const BaumWelchOptions& options, GmmHmm* model);

}  // namespace avhmm
