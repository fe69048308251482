#include "avhmm/hmm/baum_welch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "avhmm/common/log_math.h"
#include "avhmm/hmm/diagonal_kernels.h"
#include "avhmm/hmm/forward_backward.h"
#include "avhmm/hmm/gaussian.h"
#include "avhmm/hmm/outer_product_kernel.h"
#include "avhmm/hmm/reestimate.h"

namespace avhmm {
namespace {

constexpr double kNoPruning = std::numeric_limits<double>::infinity();
constexpr Eigen::Index kAccumulationBlock = 128;  // frames per rank-n update: W [~128, 128] stays in L2
constexpr int kComponentBlock = 8;  // diagonal accumulation: components per task when parallel
constexpr int kMaxSequenceTasks = 32;  // E-step tasks when parallel (each keeps its own buffers)

void run_parallel(const ParallelFor& parallel_for, int count, const std::function<void(int)>& body) {
  if (parallel_for) {
    parallel_for(count, body);
  } else {
    for (int i = 0; i < count; ++i) body(i);
  }
}

// Into *out; scratch: the scaled recursions' buffers.
Status run_forward_backward(ForwardBackwardKind kind, const Eigen::MatrixXd& log_b, const GmmHmm& model,
                            const Eigen::MatrixXd* dropped, ScaledScratch* scratch, ForwardBackward* out) {
  if (kind == ForwardBackwardKind::kScaled || dropped != nullptr) {
    Status scaled = forward_backward_scaled(log_b, model.initial, model.transition, dropped, scratch, out);
    // A sequence that needs probabilities below double's range: the log domain has them.
    // (Pruned densities fail instead: the caller recomputes them in full.)
    if (scaled.ok() || dropped != nullptr) return scaled;
  }
  auto log = forward_backward_log(log_b, model.initial, model.transition);
  if (!log.ok()) return log.status();
  *out = std::move(*log);
  return Status::Ok();
}

// What the E-step of one sequence leaves behind besides its component posteriors.
struct SequenceResult {
  Status status = Status::Ok();
  double log_likelihood = 0;
  Eigen::VectorXd first_posterior;   // γ_0 [N]
  Eigen::MatrixXd transition_counts; // Σ_t ξ_t [N, N]
  long pruned = 0;                   // (frame, component) densities left at -Inf
  int unpruned = 0;                  // 1: the pruning was not certified, done again in full
};

// The E-step buffers of one task (a run of consecutive sequences), kept from iteration to
// iteration so that, once the sizes are known, the E-step neither allocates nor faults in
// fresh pages. One per task, not per sequence: the memory grows with the parallelism, not
// with the corpus.
struct TaskScratch {
  Eigen::MatrixXd log_densities;  // log N_k(o_t) [T_s, K]
  Eigen::MatrixXd dropped;        // full: the pruning bound [T_s, N]
  Eigen::MatrixXd log_b;          // log b_j(o_t) [T_s, N]
  ScaledScratch scaled;
  ForwardBackward fb;
};

// What baum_welch() keeps across iterations; each slot is written by one task only.
struct Workspace {
  std::vector<TaskScratch> tasks;
  std::vector<SequenceResult> results;        // [S]
  std::vector<SparsePosteriors> sparse;       // diagonal: γ_t(j,m) ≥ min_posterior per sequence [S]
  Eigen::MatrixXd posteriors;                 // full: γ_t(j,m) [T, N*M], all frames
  Eigen::MatrixXd moments;                    // diagonal: [Σ γ x, Σ γ x²] [2D, N*M]
  std::vector<std::vector<int>> best_components;  // full: each frame's best component, the pruning's hint [S]
};

// The training data stacked once: centred frames [T, D] and where each sequence starts.
struct StackedData {
  Eigen::MatrixXd centered;
  Eigen::MatrixXd transposed;  // (X - c)ᵀ [D, T], a frame per contiguous column
  Eigen::MatrixXd frames;      // full models: Xᵀ [D, T], uncentred, for the E-step's tiles
  Eigen::VectorXd center, global_variance;
  std::vector<Eigen::Index> offsets;  // size S + 1
};

StackedData stack(const std::vector<Eigen::MatrixXd>& sequences, CovarianceType type) {
  StackedData data;
  data.offsets.push_back(0);
  for (const auto& s : sequences) data.offsets.push_back(data.offsets.back() + s.rows());
  const Eigen::Index D = sequences.front().cols();
  data.centered.resize(data.offsets.back(), D);
  for (size_t s = 0; s < sequences.size(); ++s)
    data.centered.middleRows(data.offsets[s], sequences[s].rows()) = sequences[s];
  data.center = data.centered.colwise().mean().transpose();
  data.centered.rowwise() -= data.center.transpose();
  data.global_variance = data.centered.colwise().squaredNorm().transpose() / double(data.centered.rows());
  data.transposed = data.centered.transpose();
  if (type == CovarianceType::kFull) {
    data.frames.resize(D, data.centered.rows());
    for (size_t s = 0; s < sequences.size(); ++s)
      data.frames.middleCols(data.offsets[s], sequences[s].rows()) = sequences[s].transpose();
  }
  return data;
}

// γ_t(j,m) = γ_t(j) c_jm N_jm(o_t) / b_j(o_t) (Rabiner eq. 54) for every pair that can reach
// min_posterior, frame by frame, components ascending: emit(t, k, γ) for those whose value
// is ≥ min_posterior (and > 0). γ_t(j,m) ≤ γ_t(j), so a state below min_posterior is
// skipped whole, and an exponent below log(min_posterior) − 1 (γ_t(j) ≤ 1) or below
// kExpUnderflow cannot reach it either; an exponent of 0 (the state's only mixture, or its
// best by a wide margin: state_log_likelihoods) is γ_t(j) exactly. No exp is spent on any
// of these (most pairs: the posteriors are nearly hard).
template <class Emit>
void component_posteriors(const GmmHmm& model, const Eigen::MatrixXd& log_weights,
                          const Eigen::MatrixXd& state_posteriors, const Eigen::MatrixXd& log_densities,
                          const Eigen::MatrixXd& log_b, double min_posterior, Emit&& emit) {
  const int N = model.num_states(), M = model.num_mixtures();
  const double cutoff = std::max(kExpUnderflow, std::log(min_posterior) - 1);  // log 0 = -Inf
  for (Eigen::Index t = 0; t < state_posteriors.rows(); ++t) {
    for (int j = 0; j < N; ++j) {
      const double g = state_posteriors(t, j);
      if (!(g >= min_posterior) || g == 0) continue;
      const double lb = log_b(t, j);
      for (int m = 0; m < M; ++m) {
        const int k = model.component(j, m);
        const double exponent = log_densities(t, k) + log_weights(j, m) - lb;
        if (exponent < cutoff) continue;
        const double v = exponent == 0 ? g : std::exp(exponent) * g;
        // Not finite where the mixture is impossible (-Inf - -Inf).
        if (std::isfinite(v) && v >= min_posterior && v != 0) emit(t, k, v);
      }
    }
  }
}

// E-step over all sequences (eq. 27 and γ_t(j,m), Rabiner eq. 54) and the sufficient
// statistics of the M-step. Returns Σ_s log P(O_s | λ).
// work: buffers and the pruning's hints (gaussian.h), kept from one iteration to the next.
Result<double> expectation(const std::vector<Eigen::MatrixXd>& sequences, const StackedData& data,
                           const GmmHmm& model, const BaumWelchOptions& options, Workspace* work,
                           SufficientStatistics* stats, IterationReport* timing) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto cache = make_gaussian_cache(model, options.kernel);
  if (!cache.ok()) return cache.status();
  const int S = static_cast<int>(sequences.size());
  const int N = model.num_states(), K = model.num_components();
  const Eigen::Index D = model.dim(), T = data.centered.rows();
  const bool diagonal = model.covariance_type == CovarianceType::kDiagonal;
  const Eigen::MatrixXd log_weights = model.weights.unaryExpr([](double w) { return std::log(w); });
  if (!diagonal) work->posteriors.setZero(T, K);  // γ_t(j,m), all frames; 0 where below min_posterior
  // Serial: one task; parallel: runs of consecutive sequences, at most kMaxSequenceTasks.
  const int tasks = options.parallel_for ? std::min(S, kMaxSequenceTasks) : 1;
  work->tasks.resize(tasks);
  work->results.resize(S);
  work->sparse.resize(S);
  work->best_components.resize(S);
  std::vector<SequenceResult>& results = work->results;

  auto one_sequence = [&](int s, TaskScratch& scratch) {
    SequenceResult& r = results[s];
    r = SequenceResult();
    // Pruned densities are certified by the scaled forward-backward (gaussian.h); where it
    // cannot certify them (or is not the one asked for), the sequence is done again in full.
    // Diagonal models are not pruned: their densities go straight into the kept buffer.
    const double beam =
        options.forward_backward == ForwardBackwardKind::kScaled ? options.density_beam : kNoPruning;
    if (diagonal) {
      scratch.log_densities.resize(sequences[s].rows(), K);
      diagonal_log_densities(cache->diagonal, sequences[s], scratch.log_densities, cache->kernel);
    } else {
      const Eigen::Ref<const Eigen::MatrixXd> columns = data.frames.middleCols(data.offsets[s], sequences[s].rows());
      scratch.log_densities = pruned_component_log_densities(model, *cache, sequences[s], beam, &scratch.dropped,
                                                             &r.pruned, &work->best_components[s], &columns);
    }
    state_log_likelihoods(model, scratch.log_densities, &scratch.log_b);
    ForwardBackward& fb = scratch.fb;
    Status status = Status::Error("not run");
    if (r.pruned > 0) {
      status = run_forward_backward(options.forward_backward, scratch.log_b, model, &scratch.dropped,
                                    &scratch.scaled, &fb);
      if (!status.ok()) {
        scratch.log_densities = component_log_densities(*cache, sequences[s]);
        state_log_likelihoods(model, scratch.log_densities, &scratch.log_b);
        r.pruned = 0;
        ++r.unpruned;
      }
    }
    if (r.pruned == 0)
      status = run_forward_backward(options.forward_backward, scratch.log_b, model, nullptr, &scratch.scaled, &fb);
    if (!status.ok()) {
      r.status = Status::Error("sequence " + std::to_string(s) + ": " + status.message());
      return;
    }
    r.log_likelihood = fb.log_likelihood;
    r.first_posterior = fb.state_posteriors.row(0).transpose();
    r.transition_counts = fb.transition_counts;
    if (diagonal) {
      SparsePosteriors& p = work->sparse[s];
      p.clear();
      Eigen::Index row = 0;
      component_posteriors(model, log_weights, fb.state_posteriors, scratch.log_densities, scratch.log_b,
                           options.min_posterior, [&](Eigen::Index t, int k, double v) {
                             for (; row < t; ++row) p.row_start.push_back(static_cast<Eigen::Index>(p.gamma.size()));
                             p.component.push_back(k);
                             p.gamma.push_back(v);
                           });
      for (; row < sequences[s].rows(); ++row) p.row_start.push_back(static_cast<Eigen::Index>(p.gamma.size()));
    } else {
      auto rows = work->posteriors.middleRows(data.offsets[s], sequences[s].rows());
      component_posteriors(model, log_weights, fb.state_posteriors, scratch.log_densities, scratch.log_b,
                           options.min_posterior, [&](Eigen::Index t, int k, double v) { rows(t, k) = v; });
    }
  };
  run_parallel(options.parallel_for, tasks, [&](int task) {
    const int first = static_cast<int>(static_cast<long>(S) * task / tasks);
    const int last = static_cast<int>(static_cast<long>(S) * (task + 1) / tasks);
    for (int s = first; s < last; ++s) one_sequence(s, work->tasks[task]);
  });

  double log_likelihood = 0;
  stats->initial = Eigen::VectorXd::Zero(N);
  stats->transitions = Eigen::MatrixXd::Zero(N, N);
  for (int s = 0; s < S; ++s) {  // fixed order: the sums do not depend on the scheduling
    if (!results[s].status.ok()) return results[s].status;
    log_likelihood += results[s].log_likelihood;
    stats->initial += results[s].first_posterior;
    stats->transitions += results[s].transition_counts;
    timing->pruned_densities += results[s].pruned;
    timing->uncertified_sequences += results[s].unpruned;
  }
  stats->num_sequences = S;
  stats->center = data.center;
  const auto accumulation_start = Clock::now();
  timing->expectation_seconds = std::chrono::duration<double>(accumulation_start - start).count();
  stats->first.resize(K, D);
  stats->occupancy.resize(K);
  if (model.covariance_type == CovarianceType::kFull) {
    // Σ_t γ_t(k) x_t x_tᵀ = W Wᵀ with W's columns √γ_t(k) x_t over the frames whose γ_t(k)
    // is at least min_posterior: a symmetric rank-n update per component in blocks of
    // frames that stay in cache (outer_product_kernel.h). In 100+ dimensions the posteriors
    // are nearly hard, so most frames drop out of most components.
    stats->second.assign(K, Eigen::MatrixXd());
    std::vector<long> used(K, 0);
    const int padded = outer_product_padded_rows(static_cast<int>(D));
    run_parallel(options.parallel_for, K, [&](int k) {
      Eigen::MatrixXd second = Eigen::MatrixXd::Zero(padded, padded);
      Eigen::RowVectorXd first = Eigen::RowVectorXd::Zero(D);
      double occupancy = 0;
      Eigen::MatrixXd weighted = Eigen::MatrixXd::Zero(padded, std::min(kAccumulationBlock, T));  // rows ≥ D stay 0
      Eigen::VectorXd root(weighted.cols());
      Eigen::Index n = 0;
      auto flush = [&] {
        if (n == 0) return;
        first.noalias() += (weighted.topLeftCorner(D, n) * root.head(n)).transpose();  // Σ √γ (√γ x) = Σ γ x
        add_outer_products(weighted.leftCols(n), second, static_cast<int>(D), options.kernel);
        n = 0;
      };
      std::vector<Eigen::Index> frames;  // the frames k accumulates, t ascending
      for (Eigen::Index t = 0; t < T; ++t) {
        const double g = work->posteriors(t, k);
        if (g >= options.min_posterior && g != 0) frames.push_back(t);
      }
      // Each frame is a jump through 18 MB (the peers' 10 minutes): fetched a few frames ahead,
      // its cache lines arrive while the earlier ones are copied.
      constexpr size_t kAhead = 4;
      const Eigen::Index line = 64 / sizeof(double);
      for (size_t i = 0; i < frames.size(); ++i) {
        if (i + kAhead < frames.size()) {
          const double* next = data.transposed.col(frames[i + kAhead]).data();
          for (Eigen::Index d = 0; d < D; d += line) __builtin_prefetch(next + d);
        }
        const Eigen::Index t = frames[i];
        const double g = work->posteriors(t, k);
        occupancy += g;
        root[n] = std::sqrt(g);
        weighted.col(n).head(D) = root[n] * data.transposed.col(t);
        if (++n == weighted.cols()) flush();
      }
      used[k] = static_cast<long>(frames.size());
      flush();
      stats->second[k] = second.topLeftCorner(D, D).triangularView<Eigen::Lower>();
      stats->first.row(k) = first;
      stats->occupancy[k] = occupancy;
    });
    for (long u : used) timing->statistics_frames += u;
  } else {
    // [Σ γ x, Σ γ x²] over the pairs the E-step kept, frame by frame (diagonal_kernels.h):
    // nearly hard posteriors leave a few components per frame. Tasks take blocks of
    // components, each scanning every sequence in order, so a component's sums are one task's,
    // t ascending, however many tasks run.
    work->moments.setZero(2 * D, K);
    stats->occupancy.setZero();
    std::vector<long> used(K, 0);
    const int blocks = options.parallel_for ? (K + kComponentBlock - 1) / kComponentBlock : 1;
    const int per_block = (K + blocks - 1) / blocks;
    run_parallel(options.parallel_for, blocks, [&](int b) {
      const int k_begin = b * per_block, k_end = std::min(K, k_begin + per_block);
      for (int s = 0; s < S; ++s)
        accumulate_posterior_moments(work->sparse[s],
                                     data.transposed.middleCols(data.offsets[s], sequences[s].rows()), k_begin,
                                     k_end, work->moments, stats->occupancy.data(), used.data(), options.kernel);
    });
    for (long u : used) timing->statistics_frames += u;
    stats->first = work->moments.topRows(D).transpose();
    stats->second_diagonal = work->moments.bottomRows(D).transpose();
  }
  timing->accumulation_seconds = std::chrono::duration<double>(Clock::now() - accumulation_start).count();
  return log_likelihood;
}

Status check_data(const std::vector<Eigen::MatrixXd>& sequences, const GmmHmm& model) {
  if (sequences.empty()) return Status::Error("baum_welch: no sequences, expected at least one");
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (sequences[s].rows() == 0)
      return Status::Error("baum_welch: sequence " + std::to_string(s) + " has no frames");
    if (sequences[s].cols() != model.dim())
      return Status::Error("baum_welch: sequence " + std::to_string(s) + " has " +
                           std::to_string(sequences[s].cols()) + " dimensions, expected the model's " +
                           std::to_string(model.dim()));
    if (!sequences[s].allFinite())
      return Status::Error("baum_welch: sequence " + std::to_string(s) + " has a NaN or infinite value");
  }
  return Status::Ok();
}

void add_counts(const IterationReport& it, TrainingReport* report) {
  report->floored_variances += it.floored_variances;
  report->repaired_covariances += it.repaired_covariances;
  report->floored_weights += it.floored_weights;
  report->reseeded_mixtures += it.reseeded_mixtures;
  report->pruned_mixtures += it.pruned_mixtures;
  report->dead_states += it.dead_states;
}

}  // namespace

Result<TrainingReport> baum_welch(const std::vector<Eigen::MatrixXd>& sequences,
                                  const BaumWelchOptions& options, GmmHmm* model) {
  assert(model != nullptr);
  if (Status s = validate(*model); !s.ok()) return Status::Error("baum_welch: initial model: " + s.message());
  AVHMM_RETURN_IF_ERROR(check_data(sequences, *model));
  if (options.max_iterations < 0) return Status::Error("baum_welch: max_iterations is negative");
  const StackedData data = stack(sequences, model->covariance_type);
  TrainingReport report;
  report.num_sequences = static_cast<int>(sequences.size());
  report.total_frames = static_cast<long>(data.centered.rows());
  using Clock = std::chrono::steady_clock;
  SufficientStatistics stats;
  Workspace workspace;
  double previous = 0;
  for (int it = 0; it <= options.max_iterations; ++it) {
    if (options.stop_requested && options.stop_requested()) return Status::Error(kTrainingCancelled);
    const auto start = Clock::now();
    IterationReport step;
    auto ll = expectation(sequences, data, *model, options, &workspace, &stats, &step);
    if (!ll.ok())
      return Status::Error("baum_welch: iteration " + std::to_string(it) + ": " + ll.message());
    const bool converged = it > 0 && options.tolerance > 0 &&
                           (*ll - previous) / std::abs(previous) < options.tolerance;
    if (converged || it == options.max_iterations) {  // this E-step evaluated the final model
      report.final_log_likelihood = *ll;
      report.converged = converged;
      break;
    }
    step.iteration = it;
    step.log_likelihood = *ll;
    const auto maximization_start = Clock::now();
    reestimate(stats, data.global_variance, options, model, &step);
    const auto end = Clock::now();
    step.maximization_seconds = std::chrono::duration<double>(end - maximization_start).count();
    step.seconds = std::chrono::duration<double>(end - start).count();
    add_counts(step, &report);
    report.iterations.push_back(step);
    if (options.progress) options.progress(step);
    previous = *ll;
  }
  return report;
}

Result<double> sequence_log_likelihood(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                                       ForwardBackwardKind kind) {
  AVHMM_RETURN_IF_ERROR(validate(model));
  if (X.cols() != model.dim())
    return Status::Error("log-likelihood: features have " + std::to_string(X.cols()) +
                         " dimensions, expected the model's " + std::to_string(model.dim()));
  if (X.rows() == 0) return Status::Error("log-likelihood: no frames");
  if (!X.allFinite()) return Status::Error("log-likelihood: features have a NaN or infinite value");
  auto cache = make_gaussian_cache(model);
  if (!cache.ok()) return cache.status();
  const Eigen::MatrixXd log_b = state_log_likelihoods(model, component_log_densities(*cache, X));
  ScaledScratch scratch;
  ForwardBackward fb;
  AVHMM_RETURN_IF_ERROR(run_forward_backward(kind, log_b, model, nullptr, &scratch, &fb));
  return fb.log_likelihood;
}

}  // namespace avhmm
