// Random AV-HMMs and audio for inversion tests: well-conditioned SPD covariances, weights
// and transitions away from zero, deterministic for a seed.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm::test {

AvHmm random_av_hmm(int num_states, int num_mixtures, int audio_dim, int visual_dim, CovarianceType type,
                    uint64_t seed);

// T frames of audio drawn near the model's audio means (so posteriors are not degenerate).
Eigen::MatrixXd random_audio(const AvHmm& model, int num_frames, uint64_t seed);

}  // namespace avhmm::test
