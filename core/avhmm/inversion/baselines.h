// Audio-to-visual estimators behind one interface: HMM inversion (the paper) and the two
// baselines of its related work, so that the claim "HMMI beats them" is measured:
//   kHmmi     EM over the visual track (invert_batch, eqs. 7/8)
//   kViterbi  the audio's Viterbi state sequence, each frame the state's visual mean
//             Σ_m c_jm μ^v_jm (Yamamoto, Nakamura & Shikano 1998)
//   kMmse     per frame Σ_jm γ^a_t(j,m) E[o_v | o_at, j, m] with γ^a from forward-backward on
//             the audio alone (Chen & Rao's HMM-based MMSE)
#pragma once

#include <string>

#include "avhmm/inversion/invert_batch.h"

namespace avhmm {

enum class InversionMethod { kHmmi, kViterbi, kMmse };

const char* inversion_method_name(InversionMethod method);  // "hmmi", "viterbi", "mmse"
Result<InversionMethod> parse_inversion_method(const std::string& name);

// The Viterbi state-mean baseline [T, K].
Result<Eigen::MatrixXd> viterbi_state_means(const ConditionalModel& model, const AudioTerms& terms);

// Any method's estimate [T, K]; `options` applies to kHmmi.
Result<Eigen::MatrixXd> estimate_visual(InversionMethod method, const ConditionalModel& model,
                                        const AudioTerms& terms, const InversionOptions& options);

}  // namespace avhmm
