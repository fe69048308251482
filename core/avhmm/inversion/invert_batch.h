// HMM inversion (Terissi & Gómez 2008, eqs. 7 and 8): the visual track O'_v that maximises
// P(O_a, O'_v | λ), by EM. Each iteration runs forward-backward on [o_at; o'_vt] for the
// posteriors γ_t(j, m), then sets every frame to the precision-weighted mean of the
// Gaussians' conditional means (eq. 7; eq. 8 is the same with B = 0 for diagonal models):
//   o'_vt = [Σ_jm γ_t(j,m) Φ^v_jm]^-1 Σ_jm γ_t(j,m) Φ^v_jm E[o_v | o_at, j, m].
// Each update is the exact maximiser of EM's auxiliary function, so log P(O_a, O'_v | λ)
// never decreases across iterations.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/expectation.h"

namespace avhmm {

enum class InversionInit {
  kAudio,   // each frame's MMSE estimate from the audio-only posteriors (fast convergence)
  kRandom,  // random draws around the model's visual means, seeded (the paper's choice)
};

struct InversionOptions {
  int max_iterations = 30;     // EM iterations at most
  double tolerance = 1e-7;     // stop when no frame's estimate moves more than this (visual units)
  InversionInit init = InversionInit::kAudio;
  uint64_t seed = 1;           // for kRandom
  // σ in frames of a Gaussian over the estimated track (inversion/visual_smoothing.h),
  // applied by invert_batch after EM and by the streaming inverter as it emits frames;
  // 0 = none (the paper's estimate). A model can ask for one (its "inversion" section).
  double smoothing_sigma_frames = 0;
};

struct InversionResult {
  Eigen::MatrixXd visual;               // O'_v [T, K] (smoothed when the options say so)
  // log P(O_a, O'_v | λ) at the initial estimate and after each iteration (non-decreasing;
  // of the EM estimate, before any smoothing).
  std::vector<double> log_likelihoods;
  int iterations = 0;
  bool converged = false;
};

Result<InversionResult> invert_batch(const ConditionalModel& model, const AudioTerms& terms,
                                     const InversionOptions& options);

// The per-frame MMSE estimate Σ_jm γ^a_t(j,m) E[o_v | o_at, j, m] with γ^a the posteriors of
// forward-backward on the audio alone ("audio" initialisation; the MMSE baseline). For a
// model with visual deltas, the MLPG track under those posteriors instead [T, K].
// log_likelihood, when given, receives log P(O_a | λ).
Result<Eigen::MatrixXd> mmse_from_audio(const ConditionalModel& model, const AudioTerms& terms,
                                        double* log_likelihood = nullptr);

// The initial estimate invert_batch starts from.
Result<Eigen::MatrixXd> initial_visual_estimate(const ConditionalModel& model, const AudioTerms& terms,
                                                const InversionOptions& options);

// EM on frames [begin, end) of `terms`, with `prior` the state distribution at `begin`
// (π for a whole utterance), starting from `visual` [end-begin, K] (K the track's), which it updates in
// place. The building block of batch and streaming inversion.
Result<InversionResult> invert_window(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                                      const Eigen::VectorXd& prior, Eigen::MatrixXd visual,
                                      const InversionOptions& options);

// Scratch of the EM loop, kept by a caller that runs it again and again (streaming
// inversion, once per frame) so that it allocates nothing once the window size settles.
struct EmScratch {
  Expectation expectation;
  Eigen::MatrixXd updated;       // [K, W]
  Eigen::MatrixXd observations;  // [D, W], models with visual deltas: [v_t; Δv_t; …] of the track
  TrajectoryStep trajectory;
};

// The E-step on the track [K, W] (estimates of frames [begin, end)): for a model with visual
// deltas on the observations it implies (scratch.observations), else on the track itself.
// open_end: as for expectation_step (streaming windows, whose newest frame has no successor yet).
Status track_expectation_step(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                              const Eigen::Ref<const Eigen::MatrixXd>& track, const Eigen::VectorXd& prior,
                              EmScratch& scratch, bool open_end = false);
// The M-step into track [K, W]: eq. (7)/(8) frame by frame, or the MLPG solve with deltas.
Status track_maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin, EmScratch& scratch,
                               Eigen::Ref<Eigen::MatrixXd> track, bool open_end = false);

// invert_window's loop on estimates laid out [K, W] (one frame per column), updated in place.
// `trace`, when given, receives the log-likelihoods, iterations and convergence (not visual).
// open_end: the window's last frame is not the utterance's (track_expectation_step).
Status run_em(const ConditionalModel& model, const AudioTerms& terms, int begin, int end, const Eigen::VectorXd& prior,
              Eigen::Ref<Eigen::MatrixXd> visual, const InversionOptions& options, EmScratch& scratch,
              InversionResult* trace = nullptr, bool open_end = false);

}  // namespace avhmm
