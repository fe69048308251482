// Additive noise for acoustic conditions (training copies and test mixtures): pink noise,
// multi-talker babble from a bank of other voices, and mixing at a given SNR. Every source
// is drawn from a seed through avhmm::Random, so a copy is the same on every platform.
//
// Levels are mean squares over the whole signal, P(x) = (1/S) Σ_n x[n]², the definition most
// augmentation recipes use (Kaldi's, MUSAN's). An utterance with long pauses therefore gets
// noise somewhat louder against its speech than an "active speech level" would give.
//
//   mix_at_snr:   y = x + g·n,   g = sqrt(P(x) / (P(n) · 10^(snr_db/10)))
//   babble:       n = Σ_k s_k[o_k + t] / sqrt(P(s_k))   (k < talkers, random segments o_k)
#pragma once

#include <cstdint>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

// Mean square of x [S]; 0 for an empty signal.
double mean_square(const std::vector<float>& x);

// Pink (1/f power) noise of n samples, unit mean square, from `seed`: white Gaussian noise
// through Paul Kellet's refined pink filter (within ±0.05 dB of 1/f above 9 Hz at 44.1 kHz;
// the slope is per octave, so it is pink at any rate).
std::vector<float> pink_noise(int n, std::uint64_t seed);

// Babble of n samples, unit mean square: `talkers` segments of different voices in `bank`
// (each at least 0.5 s; shorter ones are skipped), each at unit level, each looped when it
// is shorter than n, chosen and offset from `seed`. The bank should hold each talker at
// most once; consecutive picks avoid the same entry. Fails on an empty bank (after skipping)
// or talkers < 1.
Result<std::vector<float>> babble(const std::vector<std::vector<float>>& bank, int talkers, int n,
                                  std::uint64_t seed, double sample_rate_hz);

// x + noise scaled to snr_db (noise must be at least as long as x; its first x.size()
// samples are used). A silent x is returned unchanged. Fails on a non-finite snr_db or a
// silent noise.
Result<std::vector<float>> mix_at_snr(const std::vector<float>& x, const std::vector<float>& noise, double snr_db);

}  // namespace avhmm
