#include "avhmm/hmm/baum_welch.h"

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

void run_parallel(const ParallelFor& parallel_for, int count, const std::function<void(int)>& body) {
  if (parallel_for) {
    parallel_for(count, body);
  } else {
    for (int i = 0; i < count; ++i) body(i);
  }
}

Result<ForwardBackward> run_forward_backward(ForwardBackwardKind kind, const Eigen::MatrixXd& log_b,
                                             const GmmHmm& model) {
  if (kind == ForwardBackwardKind::kScaled) {
    auto scaled = forward_backward_scaled(log_b, model.initial, model.transition);
    if (scaled.ok()) return scaled;
    // A sequence that needs probabilities below double's range: the log domain has them.
  }
  return forward_backward_log(log_b, model.initial, model.transition);
}

// What the E-step of one sequence leaves behind besides its rows of the posteriors.
struct SequenceResult {
  Status status = Status::Ok();
  double log_likelihood = 0;
  Eigen::VectorXd first_posterior;   // γ_0 [N]
  Eigen::MatrixXd transition_counts; // Σ_t ξ_t [N, N]
  long pruned = 0;                   // (frame, component) densities left at -Inf
  int unpruned = 0;                  // 1: the pruning was not certified, done again in full
};

// The training data stacked once: centred frames [T, D] and where each sequence starts.
struct StackedData {
  Eigen::MatrixXd centered;
  Eigen::MatrixXd moments;     // diagonal models: [X - c, (X - c)²]ᵀ [2D, T], a frame per column
  Eigen::MatrixXd transposed;  // full models: (X - c)ᵀ [D, T], a frame per contiguous column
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
  if (type == CovarianceType::kDiagonal) {
    data.moments.resize(2 * D, data.centered.rows());
    data.moments << data.centered.transpose(), data.centered.cwiseAbs2().transpose();
  } else {
    data.transposed = data.centered.transpose();
    data.frames.resize(D, data.centered.rows());
    for (size_t s = 0; s < sequences.size(); ++s)
      data.frames.middleCols(data.offsets[s], sequences[s].rows()) = sequences[s].transpose();
  }
  return data;
}

// E-step over all sequences (eq. 27 and γ_t(j,m), Rabiner eq. 54) and the sufficient
// statistics of the M-step. Returns Σ_s log P(O_s | λ).
// best_components [S]: each sequence's per-frame best component, the pruning's hint, kept
// from one iteration to the next (gaussian.h).
Result<double> expectation(const std::vector<Eigen::MatrixXd>& sequences, const StackedData& data,
                           const GmmHmm& model, const BaumWelchOptions& options,
                           std::vector<std::vector<int>>* best_components, SufficientStatistics* stats,
                           IterationReport* timing) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto cache = make_gaussian_cache(model, options.kernel);
  if (!cache.ok()) return cache.status();
  const int S = static_cast<int>(sequences.size());
  const int N = model.num_states(), M = model.num_mixtures(), K = model.num_components();
  const Eigen::Index D = model.dim(), T = data.centered.rows();
  const Eigen::MatrixXd log_weights = model.weights.unaryExpr([](double w) { return std::log(w); });
  Eigen::MatrixXd posteriors(T, K);  // γ_t(j,m), all frames
  std::vector<SequenceResult> results(S);

  run_parallel(options.parallel_for, S, [&](int s) {
    SequenceResult& r = results[s];
    // Pruned densities are certified by the scaled forward-backward (gaussian.h); where it
    // cannot certify them (or is not the one asked for), the sequence is done again in full.
    const double beam =
        options.forward_backward == ForwardBackwardKind::kScaled ? options.density_beam : kNoPruning;
    Eigen::MatrixXd dropped;
    const Eigen::Ref<const Eigen::MatrixXd> columns =
        data.frames.middleCols(data.offsets[s], data.frames.cols() > 0 ? sequences[s].rows() : 0);
    Eigen::MatrixXd log_densities =
        pruned_component_log_densities(model, *cache, sequences[s], beam, &dropped, &r.pruned, &(*best_components)[s],
                                       columns.cols() > 0 ? &columns : nullptr);
    Eigen::MatrixXd log_b = state_log_likelihoods(model, log_densities);
    Result<ForwardBackward> fb = Status::Error("not run");
    if (r.pruned > 0) {
      fb = forward_backward_scaled_pruned(log_b, model.initial, model.transition, dropped);
      if (!fb.ok()) {
        log_densities = component_log_densities(*cache, sequences[s]);
        log_b = state_log_likelihoods(model, log_densities);
        r.pruned = 0;
        ++r.unpruned;
      }
    }
    if (r.pruned == 0) fb = run_forward_backward(options.forward_backward, log_b, model);
    if (!fb.ok()) {
      r.status = Status::Error("sequence " + std::to_string(s) + ": " + fb.message());
      return;
    }
    r.log_likelihood = fb->log_likelihood;
    r.first_posterior = fb->state_posteriors.row(0).transpose();
    r.transition_counts = fb->transition_counts;
    auto rows = posteriors.middleRows(data.offsets[s], sequences[s].rows());
    for (int j = 0; j < N; ++j)
      for (int m = 0; m < M; ++m) {
        const int k = model.component(j, m);
        for (Eigen::Index t = 0; t < rows.rows(); ++t) {
          // γ_t(j,m) = γ_t(j) c_jm N_jm(o_t) / b_j(o_t) ≤ γ_t(j): where γ_t(j) is below
          // min_posterior the statistics drop the pair anyway, so no exp is spent on it
          // (most pairs: the posteriors are nearly hard).
          const double g = fb->state_posteriors(t, j);
          if (!(g >= options.min_posterior) || g == 0) {
            rows(t, k) = 0;
            continue;
          }
          const double v = std::exp(log_densities(t, k) + log_weights(j, m) - log_b(t, j)) * g;
          rows(t, k) = std::isfinite(v) ? v : 0;  // zero where the mixture is impossible (-Inf - -Inf)
        }
      }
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
        const double g = posteriors(t, k);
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
        const double g = posteriors(t, k);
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
    // [Σ γ x, Σ γ x²] over the frames whose γ_t(k) is at least min_posterior, component by
    // component: nearly hard posteriors leave few frames per component (diagonal_kernels.h).
    Eigen::MatrixXd moments(2 * D, K);
    std::vector<long> used(K, 0);
    run_parallel(options.parallel_for, K, [&](int k) {
      moments.col(k).setZero();
      stats->occupancy[k] = accumulate_posterior_moments(posteriors.col(k), data.moments, options.min_posterior,
                                                         moments.col(k), &used[k], options.kernel);
    });
    for (long u : used) timing->statistics_frames += u;
    stats->first = moments.topRows(D).transpose();
    stats->second_diagonal = moments.bottomRows(D).transpose();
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
  std::vector<std::vector<int>> best_components(sequences.size());
  double previous = 0;
  for (int it = 0; it <= options.max_iterations; ++it) {
    if (options.stop_requested && options.stop_requested()) return Status::Error(kTrainingCancelled);
    const auto start = Clock::now();
    IterationReport step;
    auto ll = expectation(sequences, data, *model, options, &best_components, &stats, &step);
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
  auto fb = run_forward_backward(kind, log_b, model);
  if (!fb.ok()) return fb.status();
  return fb->log_likelihood;
}

}  // namespace avhmm
