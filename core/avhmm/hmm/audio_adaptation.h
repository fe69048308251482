// Stage 2 of the paper (Terissi & Gómez 2008, sec. 3): adapt the audio part of a trained
// AV-HMM on a speech-only corpus of many speakers, then feed the new audio parameters back.
//
//   1. audio_marginal_hmm: the audio-only HMM with the same π, A and c whose Gaussians are
//      the audio marginals N(μ^a_jm, Σ^a_jm) of the joint ones;
//   2. Baum-Welch on the audio sequences updating μ^a and Σ^a only (π, A, c fixed);
//   3. feed_back_audio, with one of two rules for each Gaussian (j, m):
//      kPaper        replace μ^a and Σ^a, keep μ^v, Σ^v and Σ^av. The joint Σ can become
//                    indefinite; such a Σ is repaired by shrinking the cross-covariance
//                    Σ^av ← s Σ^av with the largest s that leaves the Schur complement
//                    Σ^v - Σ^va (Σ^a)⁻¹ Σ^av at least 1e-3 of Σ^v (in Σ^v's whitened
//                    coordinates). Both marginals stay as they are; the count is reported.
//      kConditional  keep the conditional p(o_v | o_a, j, m): regression B = Σ^va (Σ^a)⁻¹,
//                    residual R = Σ^v - B Σ^av and intercept μ^v - B μ^a are those of the old
//                    Gaussian; the joint is rebuilt from the new audio marginal:
//                    Σ^va' = B Σ^a', Σ^v' = R + B Σ^a' Bᵀ, μ^v' = μ^v + B (μ^a' - μ^a).
//                    Positive definite by construction (a congruence of diag(Σ^a', R)).
//   For diagonal models Σ^av = 0, so both rules replace the audio blocks and nothing else.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

enum class FeedbackRule { kPaper, kConditional };

// Same π, A, c; audio marginals of every Gaussian ([N*M, D_a], [D_a, D_a]). Fails when
// audio_dim is not in [1, D) or the model is invalid.
Result<GmmHmm> audio_marginal_hmm(const AvHmm& model);

struct FeedbackReport {
  int repaired_covariances = 0;  // kPaper: joint Σ that were not positive definite
  double smallest_shrink = 1.0;  // kPaper: the smallest cross-covariance factor s used
};

// Puts the audio Gaussians of `audio` (an adapted audio_marginal_hmm of `model`) back into
// the AV-HMM by `rule`. π, A and c are taken from `model`.
Result<AvHmm> feed_back_audio(const AvHmm& model, const GmmHmm& audio, FeedbackRule rule,
                              FeedbackReport* report);

struct AdaptationOptions {
  // Baum-Welch on the audio sequences; its `update` flags are overridden to μ and Σ only.
  BaumWelchOptions training;
  FeedbackRule feedback = FeedbackRule::kConditional;
};

struct AdaptationResult {
  AvHmm model;              // the AV-HMM with the adapted audio part
  GmmHmm audio;             // the adapted audio-only HMM
  TrainingReport training;  // of the audio Baum-Welch
  FeedbackReport feedback;
};

// Steps 1-3 on audio sequences [T_s, D_a].
Result<AdaptationResult> adapt_audio(const AvHmm& model, const std::vector<Eigen::MatrixXd>& audio_sequences,
                                     const AdaptationOptions& options);

}  // namespace avhmm
