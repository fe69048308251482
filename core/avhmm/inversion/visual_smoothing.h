// Temporal smoothing of an estimated visual track: each frame becomes the Gaussian-weighted
// mean of its neighbours,
//   ô_t = Σ_{k=−R..F} w_k o'_{t+k} / Σ_{k=−R..F} w_k,   w_k = exp(−k² / 2σ²),   R = ⌈2σ⌉,
// with F = R offline and F = min(R, L) when streaming at lag L (the frames after t + L are
// not known yet), and the sums cut at the utterance's (or the window's) edges.
//
// Why: HMM inversion switches between a few states' regressions, so its track has steps a
// real mouth does not make. On the shipped GRID model, σ = 1 frame raised GRID's own held-out
// ACC from 0.751 to 0.765 (σ 1.5 and 2 less) and the lip-opening r of voices it never heard
// from 0.445 to 0.485 (docs/reproduction.md, "Real voices"); a one-sided (past-only) kernel
// did not help the live model at L = 0, so a model streamed at L = 0 should not smooth. The principled alternative is visual
// dynamics in the model (issue "ACC ≥ 0.78"); this is the cheap one.
//
// Shapes: tracks are [K, T] (one frame per column), as the inversion keeps them.
#pragma once

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

// The largest σ accepted, in frames (beyond it the face would lag by seconds).
constexpr double kMaxSmoothingSigmaFrames = 10.0;

// Fails unless σ is finite and in [0, kMaxSmoothingSigmaFrames]; 0 = no smoothing.
Status validate_smoothing_sigma(double sigma_frames);

// R = ⌈2σ⌉ (0 for σ = 0).
int smoothing_radius(double sigma_frames);

// ô for column t of track [K, W], from columns max(0, t − R) .. min(W − 1, t + max_future).
void smooth_frame(const Eigen::Ref<const Eigen::MatrixXd>& track, int t, double sigma_frames, int max_future,
                  Eigen::Ref<Eigen::VectorXd> out);

// The whole track smoothed offline (F = R); σ = 0 returns it unchanged.
Eigen::MatrixXd smooth_track(const Eigen::Ref<const Eigen::MatrixXd>& track, double sigma_frames);

}  // namespace avhmm
