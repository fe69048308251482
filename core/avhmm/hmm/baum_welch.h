// Baum-Welch (EM) training of a GmmHmm over many sequences (Rabiner 1989, eqs. 40, 52-54),
// with the numerical safeguards a 100+-dimensional full-covariance model needs.
//
// One iteration: E-step per sequence (component densities, forward-backward, component
// posteriors γ_t(j,m) [T, N*M]), then sufficient statistics per component over all frames
// as matrix products (Σ_t γ_t o_t oᵀ_t = Xᵀ diag(γ) X as a rank-T update, not T rank-1
// updates), then the M-step with floors and repairs, each counted in the report.
//
// Parallelism: the caller passes parallel_for; the core starts no threads (wasm has none).
// The E-step runs in parallel over runs of consecutive sequences (at most 32 tasks, each
// with its own buffers), the accumulation over components (diagonal: blocks of 8); every
// result slot is written by one task and reduced in a fixed order, so the numbers do not
// depend on the number of threads.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/hmm/gaussian_projection.h"
#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm {

// Runs body(0) … body(count-1), in any order and possibly concurrently; returns when all
// have finished. Empty = serial loop.
using ParallelFor = std::function<void(int count, const std::function<void(int)>& body)>;

enum class ForwardBackwardKind {
  kScaled,  // forward_backward_scaled: fast; a sequence it cannot represent goes to the log domain
  kLog,     // forward_backward_log: slower, cannot underflow
};

enum class DeadMixturePolicy {
  kReseed,  // split the state's heaviest live mixture in two along its widest axis
  kPrune,   // set the weight to 0 for good (the mixture stops contributing)
};

// What one iteration did. iteration k's log_likelihood is that of the model before its
// M-step (after k updates), as hmm_numpy.py and pomegranate report it.
struct IterationReport {
  int iteration = 0;
  double log_likelihood = 0;  // Σ_sequences log P(O | λ)
  double seconds = 0;         // E-step + M-step, wall clock
  double expectation_seconds = 0;   // of which: densities, forward-backward, posteriors
  double accumulation_seconds = 0;  //           sufficient statistics (Σ γ o, Σ γ o oᵀ)
  double maximization_seconds = 0;  //           M-step
  long statistics_frames = 0;       // Σ_k frames accumulated into component k (after min_posterior)
  long pruned_densities = 0;        // (frame, component) pairs the E-step pruned (density_beam)
  int uncertified_sequences = 0;    // sequences whose pruning was not certified: done in full
  int floored_variances = 0;      // variances (diagonal entries) raised to the floor
  int repaired_covariances = 0;   // full Σ not positive definite after ridge: diagonal raised
  int floored_weights = 0;        // mixture weights raised to weight_floor
  int reseeded_mixtures = 0;      // dead mixtures re-seeded by splitting (kReseed)
  int pruned_mixtures = 0;        // dead mixtures given weight 0 (kPrune)
  int dead_states = 0;            // states with (almost) no occupancy: parameters kept
};

struct TrainingReport {
  std::vector<IterationReport> iterations;
  double final_log_likelihood = 0;  // of the returned model (one E-step more than M-steps)
  bool converged = false;           // relative LL change fell below the tolerance
  long total_frames = 0;
  int num_sequences = 0;
  // Totals over all iterations.
  int floored_variances = 0, repaired_covariances = 0, floored_weights = 0;
  int reseeded_mixtures = 0, pruned_mixtures = 0, dead_states = 0;
};

// Which parameters the M-step re-estimates (stage 2 of the paper updates only μ and Σ).
struct UpdateFlags {
  bool initial = true, transition = true, weights = true, means = true, covariances = true;
};

struct BaumWelchOptions {
  int max_iterations = 20;       // M-steps at most
  // Stop when (LL_k - LL_{k-1}) / |LL_{k-1}| < tolerance; 0 runs all max_iterations.
  double tolerance = 1e-4;
  // Every variance (full: every diagonal entry) ≥ variance_floor × the data's global
  // variance in that dimension (HTK's vFloor idea) and ≥ min_variance (absolute, so that a
  // constant dimension still gets a positive-definite Gaussian).
  double variance_floor = 1e-3;
  double min_variance = 1e-6;
  // Added to the diagonal of every full covariance after flooring (absolute, in data
  // units; the same as hmm_numpy.py --reg). Makes Σ from < D distinct frames invertible;
  // a Σ still not positive definite gets its diagonal raised (repaired_covariances).
  double ridge = 1e-3;
  // Mixture weights ≥ weight_floor, then renormalised (pruned mixtures stay at 0).
  double weight_floor = 1e-5;
  // A mixture with occupancy Σ_t γ_t(j,m) below this many frames is dead (0 disables);
  // a state whose total occupancy is below it keeps its previous parameters.
  double min_mixture_occupancy = 1.0;
  DeadMixturePolicy dead_mixtures = DeadMixturePolicy::kReseed;
  // Frames with γ_t(j,m) below this are left out of (j,m)'s statistics (occupancy and
  // moments alike; full and diagonal covariances). Changes the estimates by at most
  // T·min_posterior relative to an occupancy of one frame, and makes the accumulation several
  // times cheaper where posteriors are nearly hard. 0 = exact.
  double min_posterior = 1e-10;
  // Full covariances, scaled forward-backward: the E-step skips, frame by frame, a component
  // whose log-likelihood a partial sum of its distance bounds to more than density_beam nats
  // below the frame's reference component, and the forward-backward certifies that the
  // posterior mass this can have moved is ≤ 1e-12 (else the sequence is done again in full;
  // gaussian.h, pruned_component_log_densities). 50 nats leave each pruned pair < 2e-22 of
  // its frame's likelihood: on the peers' 10-minute data every sequence certifies down to 35
  // and none at 30, where 1e-12 ≈ e^-28 is reached. +Inf computes every density.
  double density_beam = 50;
  ForwardBackwardKind forward_backward = ForwardBackwardKind::kScaled;
  // The density and accumulation kernels (gaussian_projection.h, diagonal_kernels.h).
  // kPortable gives the same model bits on every CPU; the default, the fastest this CPU
  // has, differs from it by rounding.
  ProjectionKernel kernel = fastest_projection_kernel();
  UpdateFlags update;
  ParallelFor parallel_for;                              // empty: serial
  std::function<void(const IterationReport&)> progress;  // after every iteration; may be empty
  // Asked before every iteration's E-step; true stops training with the Status
  // kTrainingCancelled (*model then holds the last completed model). May be empty.
  std::function<bool()> stop_requested;
};

// The message of the Status a training stopped by stop_requested (or by a progress
// callback, training/train_corpus.h) returns.
inline constexpr const char* kTrainingCancelled = "training cancelled";

// Trains *model in place from sequences (each [T_s, D], D = model->dim()). On success
// *model is the re-estimated model; on failure (invalid model or data, underflow in the
// scaled forward-backward, …) it holds the last model that was completed and the Status
// says which sequence / iteration failed.
Result<TrainingReport> baum_welch(const std::vector<Eigen::MatrixXd>& sequences,
                                  const BaumWelchOptions& options, GmmHmm* model);

// log P(O | λ) of one sequence [T, D].
Result<double> sequence_log_likelihood(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                                       ForwardBackwardKind kind = ForwardBackwardKind::kScaled);

}  // namespace avhmm
