#include "avhmm/hmm/gaussian.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Cholesky>

#include "avhmm/common/log_math.h"
#include "avhmm/hmm/avx2_kernel.h"

namespace avhmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
constexpr double kProbabilityTolerance = 1e-6;

std::string component_name(const GmmHmm& model, int k) {
  const int m = model.num_mixtures() > 0 ? model.num_mixtures() : 1;
  return "covariance of state " + std::to_string(k / m) + " mixture " + std::to_string(k % m) +
         " (component " + std::to_string(k) + ")";
}

std::string shape(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

Status check_distribution(const std::string& what, const Eigen::Ref<const Eigen::VectorXd>& p) {
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i]) || p[i] < 0)
      return Status::Error(what + " entry " + std::to_string(i) + " is " + std::to_string(p[i]) +
                           ", expected a probability in [0, 1]");
  const double s = p.sum();
  if (std::abs(s - 1.0) > kProbabilityTolerance)
    return Status::Error(what + " sums to " + std::to_string(s) + ", expected 1");
  return Status::Ok();
}

}  // namespace

Result<GaussianCache> make_gaussian_cache(const GmmHmm& model, ProjectionKernel kernel) {
  GaussianCache cache;
  cache.covariance_type = model.covariance_type;
  cache.means = model.means;
  const int K = model.num_components(), D = model.dim();
  if (static_cast<int>(model.covariances.size()) != K)
    return Status::Error("gaussian cache: " + std::to_string(model.covariances.size()) +
                         " covariances, expected N*M = " + std::to_string(K));
  cache.log_determinants.resize(K);
  cache.kernel = kernel;
  if (model.covariance_type == CovarianceType::kDiagonal) {
    cache.inverse_variances.resize(K, D);
    for (int k = 0; k < K; ++k) {
      const Eigen::VectorXd var = model.covariances[k].diagonal();
      for (int d = 0; d < D; ++d)
        if (!(var[d] > 0) || !std::isfinite(var[d]))
          return Status::Error(component_name(model, k) + ": variance " + std::to_string(d) + " is " +
                               std::to_string(var[d]) + ", expected > 0 (not positive definite)");
      cache.inverse_variances.row(k) = var.cwiseInverse().transpose();
      cache.log_determinants[k] = var.array().log().sum();
    }
    cache.diagonal = make_diagonal_density_weights(cache.means, cache.inverse_variances, cache.log_determinants);
  } else {
    cache.projections.reserve(K);
    for (int k = 0; k < K; ++k) {
      Eigen::LLT<Eigen::MatrixXd> llt(model.covariances[k]);
      if (llt.info() != Eigen::Success || !model.covariances[k].allFinite())
        return Status::Error(component_name(model, k) + " is not positive definite (Cholesky failed)");
      const Eigen::MatrixXd cholesky = llt.matrixL();
      cache.log_determinants[k] = 2.0 * cholesky.diagonal().array().log().sum();
      cache.projections.push_back(make_gaussian_projection(cholesky, model.means.row(k).transpose()));
    }
  }
  return cache;
}

Eigen::MatrixXd component_log_densities(const GaussianCache& cache,
                                        const Eigen::Ref<const Eigen::MatrixXd>& X) {
  assert(X.cols() == cache.dim());
  const Eigen::Index T = X.rows(), D = X.cols(), K = cache.num_components();
  Eigen::MatrixXd out(T, K);
  if (cache.covariance_type == CovarianceType::kDiagonal) {
    diagonal_log_densities(cache.diagonal, X, out, cache.kernel);
    return out;
  }
  Eigen::VectorXd distances(T);
  Eigen::MatrixXd no_extra(0, T);
  for (Eigen::Index k = 0; k < K; ++k) {
    const double constant = D * kLog2Pi + cache.log_determinants[k];
    project_frames(cache.projections[k], X, distances, no_extra, cache.kernel);  // ‖L⁻¹(o - μ)‖²
    out.col(k) = -0.5 * (distances.array() + constant);
  }
  return out;
}

namespace {

// Rows of ‖L⁻¹(o − μ)‖² at which the E-step's pruning compares a pair's partial sum with its
// limit (multiples of kProjectionRowStep, those below D, then D itself). Every pair is
// computed to the first; denser early, where most pairs leave (on the peers' MFCCs half the
// pruned pairs can leave by row 48, a sixth of the full triangle's work), sparse late, where
// regrouping a tile costs as much as a few of its rows. The sums only
// grow, so a pair is pruned iff its full distance is beyond its limit, whatever the
// checkpoints: they decide the work, not the result.
constexpr int kCheckpoints[] = {24, 32, 48, 64, 96};

}  // namespace

Eigen::MatrixXd pruned_component_log_densities(const GmmHmm& model, const GaussianCache& cache,
                                               const Eigen::Ref<const Eigen::MatrixXd>& X, double beam,
                                               Eigen::MatrixXd* dropped, long* pruned,
                                               std::vector<int>* best_components,
                                               const Eigen::Ref<const Eigen::MatrixXd>* columns) {
  assert(dropped != nullptr);
  const Eigen::Index T = X.rows();
  const int D = static_cast<int>(X.cols());
  const int K = cache.num_components(), N = model.num_states(), M = model.num_mixtures();
  dropped->setConstant(T, N, kLogZero);
  if (pruned != nullptr) *pruned = 0;
  if (cache.covariance_type != CovarianceType::kFull || !(beam < std::numeric_limits<double>::infinity()))
    return component_log_densities(cache, X);
  assert(X.cols() == cache.dim());
  Eigen::VectorXd log_weight(K), constant(K);
  std::vector<int> live;  // components of non-zero weight; the others are -Inf, exactly what they contribute
  for (int k = 0; k < K; ++k) {
    log_weight[k] = std::log(model.weights(k / M, k % M));
    constant[k] = D * kLog2Pi + cache.log_determinants[k];
    if (log_weight[k] != kLogZero) live.push_back(k);
  }
  std::vector<int> checkpoints;
  for (int c : kCheckpoints)
    if (c < D) checkpoints.push_back(c);
  checkpoints.push_back(D);
  const int screen = checkpoints.front();

  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(T, K, kLogZero);
  Eigen::MatrixXd partial(T, K);  // Σ_{i<r} z_i² of each pair, as far as it has been computed
  Eigen::MatrixXd transposed;  // the tiles gather frames from [D, T]
  if (columns == nullptr) transposed = X.transpose();
  const Eigen::Ref<const Eigen::MatrixXd> by_column =
      columns != nullptr ? *columns : Eigen::Ref<const Eigen::MatrixXd>(transposed);
  assert(by_column.rows() == D && by_column.cols() == T);
  std::vector<double> scratch;
  ProjectionTile tile;
  // Runs the pairs (frames[0 …], k), all computed to the same row, on to row_end, 8 at a time.
  auto advance = [&](int k, const std::vector<Eigen::Index>& frames, int rows_done, int row_end) {
    for (size_t i = 0; i < frames.size(); i += kProjectionTileFrames) {
      tile.count = static_cast<int>(std::min<size_t>(kProjectionTileFrames, frames.size() - i));
      for (int f = 0; f < tile.count; ++f) {
        tile.frames[f] = frames[i + f];
        tile.partial[f] = partial(frames[i + f], k);
      }
      tile.rows_done = rows_done;
      project_tile_rows(cache.projections[k], by_column, row_end, cache.kernel, &tile, &scratch);
      for (int f = 0; f < tile.count; ++f) partial(frames[i + f], k) = tile.partial[f];
    }
  };
  auto log_density = [&](Eigen::Index t, int k) { return -0.5 * (partial(t, k) + constant[k]); };

  // 1. Every pair to the first checkpoint.
  std::vector<Eigen::Index> all(T);
  std::iota(all.begin(), all.end(), Eigen::Index{0});
  partial.setZero();
  for (int k : live) advance(k, all, 0, screen);
  // 2. Each frame's reference, computed in full: the hint where the caller has one (the
  // previous iteration's best), else the component the first rows favour (their partial
  // sum scaled to D rows). Its ℓ bounds the frame's best from below, which is all the limits need.
  std::vector<int> reference(T);
  const bool hinted = best_components != nullptr && static_cast<Eigen::Index>(best_components->size()) == T;
  for (Eigen::Index t = 0; t < T; ++t) {
    int choice = -1;
    if (hinted) {
      const int h = (*best_components)[t];
      if (h >= 0 && h < K && log_weight[h] != kLogZero) choice = h;
    }
    if (choice < 0) {
      double top = kLogZero;
      for (int k : live) {
        const double score = log_weight[k] - 0.5 * (partial(t, k) * (double(D) / screen) + constant[k]);
        if (choice < 0 || score > top) choice = k, top = score;
      }
    }
    reference[t] = choice;
  }
  std::vector<double> threshold(T);  // the frame's reference ℓ minus the beam
  for (int k : live) {
    std::vector<Eigen::Index> frames;
    for (Eigen::Index t = 0; t < T; ++t)
      if (reference[t] == k) frames.push_back(t);
    if (screen < D) advance(k, frames, screen, D);
    for (Eigen::Index t : frames) {
      out(t, k) = log_density(t, k);
      threshold[t] = out(t, k) + log_weight[k] - beam;
    }
  }
  // 3. The other pairs, checkpoint by checkpoint: ℓ_k < threshold ⟺ ‖L⁻¹(o − μ)‖² >
  // 2 (log c_k − threshold) − constant_k, and the partial sum is a lower bound of the norm.
  long count = static_cast<long>(K - live.size()) * T;
  // Per frame and state: how many pairs were pruned, and the largest bound of their ℓ.
  Eigen::MatrixXi dropped_components = Eigen::MatrixXi::Zero(T, N);
  Eigen::MatrixXd dropped_bound = Eigen::MatrixXd::Constant(T, N, kLogZero);
  for (int k : live) {
    const int j = k / M;
    std::vector<Eigen::Index> alive, kept;
    for (Eigen::Index t = 0; t < T; ++t)
      if (reference[t] != k) alive.push_back(t);
    int rows_done = screen;
    for (size_t c = 0; c < checkpoints.size() && !alive.empty(); ++c) {
      if (checkpoints[c] > rows_done) {
        advance(k, alive, rows_done, checkpoints[c]);
        rows_done = checkpoints[c];
      }
      // Without branches: whether a pair goes is as good as random to the branch predictor.
      kept.resize(alive.size());
      size_t n = 0;
      for (Eigen::Index t : alive) {
        const double sum = partial(t, k);
        const bool out_of_beam = sum > 2 * (log_weight[k] - threshold[t]) - constant[k];
        kept[n] = t;
        n += !out_of_beam;
        dropped_components(t, j) += out_of_beam;  // ℓ_k(t) ≤ log c_k − ½ (partial + constant_k) < threshold
        const double bound = out_of_beam ? log_weight[k] - 0.5 * (sum + constant[k]) : kLogZero;
        dropped_bound(t, j) = std::max(dropped_bound(t, j), bound);
      }
      kept.resize(n);
      alive.swap(kept);
    }
    for (Eigen::Index t : alive) out(t, k) = log_density(t, k);
  }
  // A state's n pruned pairs add at most n e^bound to b_j(o_t), bound the largest of their
  // partial-sum bounds (each below the frame's threshold, most far below: the certificate
  // then has room for long sequences).
  for (int j = 0; j < N; ++j)
    for (Eigen::Index t = 0; t < T; ++t)
      if (const int n = dropped_components(t, j); n > 0) {
        (*dropped)(t, j) = dropped_bound(t, j) + std::log(static_cast<double>(n));
        count += n;
      }
  if (best_components != nullptr) {  // the next call's hint
    best_components->assign(T, 0);
    for (Eigen::Index t = 0; t < T; ++t) {
      int top = reference[t];
      for (int k : live)
        if (out(t, k) + log_weight[k] > out(t, top) + log_weight[top]) top = k;
      (*best_components)[t] = top;
    }
  }
  if (pruned != nullptr) *pruned = count;
  return out;
}

namespace {

// The branch-free passes of state_log_likelihoods over one state's M columns [T]: mx = max_m
// of the terms c_m + w_m, best = how many equal it, second = the largest of the others
// (-Inf if none). AVX2 where the CPU has it: additions, comparisons and selections only,
// which are exact, so the same bits as the portable loops.
#if AVHMM_AVX2_KERNEL
__attribute__((target("avx2"))) void mixture_extremes_avx2(const double* first_column, Eigen::Index stride,
                                                         const double* log_weight, int M, Eigen::Index T, double* mx,
                                                         double* second, double* best) {
  const __m256d zero_log = _mm256_set1_pd(kLogZero), one = _mm256_set1_pd(1.0);
  Eigen::Index t = 0;
  for (; t + 4 <= T; t += 4) {
    __m256d top = zero_log;
    for (int m = 0; m < M; ++m) {  // std::max(top, term) = term > top ? term : top
      const __m256d term = _mm256_add_pd(_mm256_loadu_pd(first_column + m * stride + t), _mm256_set1_pd(log_weight[m]));
      top = _mm256_max_pd(term, top);
    }
    __m256d other = zero_log, count = _mm256_setzero_pd();
    for (int m = 0; m < M; ++m) {
      const __m256d term = _mm256_add_pd(_mm256_loadu_pd(first_column + m * stride + t), _mm256_set1_pd(log_weight[m]));
      const __m256d below = _mm256_cmp_pd(term, top, _CMP_LT_OQ);
      other = _mm256_max_pd(_mm256_blendv_pd(zero_log, term, below), other);
      count = _mm256_add_pd(count, _mm256_andnot_pd(below, one));
    }
    _mm256_storeu_pd(mx + t, top);
    _mm256_storeu_pd(second + t, other);
    _mm256_storeu_pd(best + t, count);
  }
  for (; t < T; ++t) {
    double top = kLogZero, other = kLogZero, count = 0;
    for (int m = 0; m < M; ++m) top = std::max(top, first_column[m * stride + t] + log_weight[m]);
    for (int m = 0; m < M; ++m) {
      const double term = first_column[m * stride + t] + log_weight[m];
      other = std::max(other, term < top ? term : kLogZero);
      count += term < top ? 0.0 : 1.0;
    }
    mx[t] = top;
    second[t] = other;
    best[t] = count;
  }
}

const bool kHasAvx2 = __builtin_cpu_supports("avx2");
#endif

void mixture_extremes(const double* first_column, Eigen::Index stride, const double* log_weight, int M, Eigen::Index T,
                      double* mx, double* second, double* best) {
#if AVHMM_AVX2_KERNEL
  if (kHasAvx2) return mixture_extremes_avx2(first_column, stride, log_weight, M, T, mx, second, best);
#endif
  std::fill(mx, mx + T, kLogZero);
  for (int m = 0; m < M; ++m) {
    const double* column = first_column + m * stride;
    const double w = log_weight[m];
    for (Eigen::Index t = 0; t < T; ++t) mx[t] = std::max(mx[t], column[t] + w);
  }
  std::fill(second, second + T, kLogZero);
  std::fill(best, best + T, 0.0);
  for (int m = 0; m < M; ++m) {
    const double* column = first_column + m * stride;
    const double w = log_weight[m];
    // term ≤ mx always, so term < mx is "not a best term" (GCC vectorises < but not ==).
    for (Eigen::Index t = 0; t < T; ++t) {
      const double term = column[t] + w;
      second[t] = std::max(second[t], term < mx[t] ? term : kLogZero);
      best[t] += term < mx[t] ? 0.0 : 1.0;
    }
  }
}

}  // namespace

Eigen::MatrixXd state_log_likelihoods(const GmmHmm& model,
                                      const Eigen::Ref<const Eigen::MatrixXd>& component_log_densities) {
  Eigen::MatrixXd out;
  state_log_likelihoods(model, component_log_densities, &out);
  return out;
}

void state_log_likelihoods(const GmmHmm& model, const Eigen::Ref<const Eigen::MatrixXd>& component_log_densities,
                           Eigen::MatrixXd* out) {
  const int N = model.num_states(), M = model.num_mixtures();
  assert(component_log_densities.cols() == N * M);
  const Eigen::Index T = component_log_densities.rows(), stride = component_log_densities.outerStride();
  out->resize(T, N);
  // A term below this (relative to the frame's best) is < 2^-54 / M: added to the sum of
  // the terms that equal the best (an integer ≥ 1), all of them round away, so the sum is
  // that count exactly. Nearly hard mixtures make this the common case, with no exp or log.
  const double negligible = std::log(0x1p-54 / M) - 1;
  std::vector<double> log_weight(static_cast<size_t>(M)), second(static_cast<size_t>(T)), best(static_cast<size_t>(T));
  for (int j = 0; j < N; ++j) {
    for (int m = 0; m < M; ++m) log_weight[m] = std::log(model.weights(j, m));
    const double* first_column = component_log_densities.data() + model.component(j, 0) * stride;
    double* mx = out->col(j).data();  // max_m of the terms, then log b_j
    // Branch-free passes over the frames (they vectorise): the best term, how many terms
    // equal it, and the largest of the others.
    mixture_extremes(first_column, stride, log_weight.data(), M, T, mx, second.data(), best.data());
    for (Eigen::Index t = 0; t < T; ++t) {
      if (mx[t] == kLogZero) continue;  // log b = -Inf
      if (second[t] - mx[t] < negligible) {  // also when second is -Inf
        mx[t] += best[t] == 1 ? 0.0 : std::log(best[t]);  // log 1 = 0: no call
        continue;
      }
      // exp(0) = 1 and exp below kExpUnderflow = 0 exactly: no call for either.
      double sum = 0;
      for (int m = 0; m < M; ++m) {
        const double d = first_column[m * stride + t] + log_weight[m] - mx[t];
        sum += d == 0 ? 1.0 : d > kExpUnderflow ? std::exp(d) : 0.0;
      }
      mx[t] += std::log(sum);
    }
  }
}

Status validate(const GmmHmm& model) {
  const Eigen::Index N = model.initial.size();
  const Eigen::Index M = model.weights.cols();
  const Eigen::Index D = model.means.cols();
  if (N < 1) return Status::Error("initial has 0 states, expected N >= 1");
  if (M < 1) return Status::Error("weights has 0 mixtures, expected M >= 1");
  if (D < 1) return Status::Error("means has 0 dimensions, expected D >= 1");
  if (model.transition.rows() != N || model.transition.cols() != N)
    return Status::Error("transition is " + shape(model.transition.rows(), model.transition.cols()) +
                         ", expected " + shape(N, N));
  if (model.weights.rows() != N)
    return Status::Error("weights is " + shape(model.weights.rows(), M) + ", expected " + shape(N, M));
  if (model.means.rows() != N * M)
    return Status::Error("means is " + shape(model.means.rows(), D) + ", expected " + shape(N * M, D) +
                         " (N*M rows)");
  if (static_cast<Eigen::Index>(model.covariances.size()) != N * M)
    return Status::Error("covariances has " + std::to_string(model.covariances.size()) +
                         " matrices, expected N*M = " + std::to_string(N * M));
  AVHMM_RETURN_IF_ERROR(check_distribution("initial", model.initial));
  for (Eigen::Index i = 0; i < N; ++i)
    AVHMM_RETURN_IF_ERROR(check_distribution("transition row " + std::to_string(i),
                                             model.transition.row(i).transpose()));
  for (Eigen::Index j = 0; j < N; ++j)
    AVHMM_RETURN_IF_ERROR(check_distribution("weights row " + std::to_string(j) + " (state " +
                                             std::to_string(j) + ")", model.weights.row(j).transpose()));
  for (Eigen::Index k = 0; k < N * M; ++k)
    for (Eigen::Index d = 0; d < D; ++d)
      if (!std::isfinite(model.means(k, d)))
        return Status::Error("means row " + std::to_string(k) + " column " + std::to_string(d) + " is " +
                             std::to_string(model.means(k, d)) + ", expected a finite value");
  for (Eigen::Index k = 0; k < N * M; ++k) {
    const Eigen::MatrixXd& s = model.covariances[k];
    const std::string name = component_name(model, static_cast<int>(k));
    if (s.rows() != D || s.cols() != D)
      return Status::Error(name + " is " + shape(s.rows(), s.cols()) + ", expected " + shape(D, D));
    if (!s.allFinite()) return Status::Error(name + " has a non-finite entry");
    const double scale = s.cwiseAbs().maxCoeff();
    if (model.covariance_type == CovarianceType::kDiagonal) {
      Eigen::MatrixXd off = s;
      off.diagonal().setZero();
      if (!off.isZero(0.0)) return Status::Error(name + " has non-zero off-diagonal entries, expected diagonal");
      for (Eigen::Index d = 0; d < D; ++d)
        if (!(s(d, d) > 0))
          return Status::Error(name + ": variance " + std::to_string(d) + " is " + std::to_string(s(d, d)) +
                               ", expected > 0 (positive definite)");
      continue;
    }
    if ((s - s.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
      return Status::Error(name + " is not symmetric");
    Eigen::LLT<Eigen::MatrixXd> llt(s);
    if (llt.info() != Eigen::Success) return Status::Error(name + " is not positive definite");
  }
  return Status::Ok();
}

}  // namespace avhmm
