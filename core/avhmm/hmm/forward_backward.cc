#include "avhmm/hmm/forward_backward.h"

#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "avhmm/common/log_math.h"
#include "avhmm/hmm/avx2_kernel.h"

namespace avhmm {
namespace {

Status check_inputs(const char* who, const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                    const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition) {
  const Eigen::Index n = initial.size();
  const std::string w = who;
  if (n == 0) return Status::Error(w + ": initial has no states, expected N >= 1");
  if (transition.rows() != n || transition.cols() != n)
    return Status::Error(w + ": transition is " + std::to_string(transition.rows()) + "x" +
                         std::to_string(transition.cols()) + ", expected " + std::to_string(n) +
                         "x" + std::to_string(n) + " (N from initial)");
  if (log_emission.cols() != n)
    return Status::Error(w + ": log_emission has " + std::to_string(log_emission.cols()) +
                         " columns, expected N = " + std::to_string(n));
  if (log_emission.rows() == 0) return Status::Error(w + ": log_emission has no frames, expected T >= 1");
  if (!(initial.array() >= 0).all() || !initial.allFinite())
    return Status::Error(w + ": initial has a negative or non-finite probability");
  if (!(transition.array() >= 0).all() || !transition.allFinite())
    return Status::Error(w + ": transition has a negative or non-finite probability");
  for (Eigen::Index t = 0; t < log_emission.rows(); ++t)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = log_emission(t, j);
      if (std::isnan(v) || v == std::numeric_limits<double>::infinity())
        return Status::Error(w + ": log_emission(" + std::to_string(t) + ", " + std::to_string(j) +
                             ") is " + (std::isnan(v) ? "NaN" : "+Inf") +
                             ", expected a log-likelihood (finite or -Inf)");
    }
  return Status::Ok();
}

// log Σ_i exp(a_i + b_i) over two columns, kLogZero when every term is.
double log_sum_exp_of_sum(const double* a, const double* b, Eigen::Index n) {
  double mx = kLogZero;
  for (Eigen::Index i = 0; i < n; ++i) mx = std::max(mx, a[i] + b[i]);
  if (mx == kLogZero) return kLogZero;
  double s = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = a[i] + b[i] - mx;
    if (d > kExpUnderflow) s += std::exp(d);
  }
  return mx + std::log(s);
}

}  // namespace

namespace {

Result<ForwardBackward> log_domain(const Eigen::Ref<const Eigen::MatrixXd>& log_emission, const Eigen::VectorXd& initial,
                                   const Eigen::MatrixXd& transition, bool with_transition_counts) {
  AVHMM_RETURN_IF_ERROR(check_inputs("forward_backward_log", log_emission, initial, transition));
  const Eigen::Index T = log_emission.rows(), N = initial.size();
  // Frames are columns internally so that a frame's N values are contiguous; log_a's
  // column j is log A(:, j) (forward), log_at's column i is log A(i, :) (backward).
  const Eigen::MatrixXd le = log_emission.transpose();             // [N, T]
  // std::log, not Eigen's vectorised log, which clamps subnormal probabilities.
  const Eigen::MatrixXd log_a = transition.unaryExpr([](double v) { return std::log(v); });
  const Eigen::MatrixXd log_at = log_a.transpose();
  Eigen::MatrixXd la(N, T), lb(N, T);

  // Forward (Rabiner eq. 19-20): log α_t(j) = log b_j(o_t) + log Σ_i α_{t-1}(i) a_ij.
  la.col(0) = initial.unaryExpr([](double v) { return std::log(v); }) + le.col(0);
  for (Eigen::Index t = 1; t < T; ++t)
    for (Eigen::Index j = 0; j < N; ++j)
      la(j, t) = le(j, t) + log_sum_exp_of_sum(&la(0, t - 1), &log_a(0, j), N);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(N);
  const double ll = log_sum_exp_of_sum(&la(0, T - 1), zeros.data(), N);
  if (!std::isfinite(ll))
    return Status::Error("forward_backward_log: the sequence has zero probability under the model "
                         "(log P(O | lambda) = -Inf)");

  // Backward (eq. 24-25): log β_t(i) = log Σ_j a_ij b_j(o_{t+1}) β_{t+1}(j).
  lb.col(T - 1).setZero();
  Eigen::VectorXd next(N);
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    next = le.col(t + 1) + lb.col(t + 1);
    for (Eigen::Index i = 0; i < N; ++i) lb(i, t) = log_sum_exp_of_sum(&log_at(0, i), next.data(), N);
  }

  ForwardBackward out;
  // γ_t(j) = α_t(j) β_t(j) / P(O | λ) (eq. 27), renormalised against rounding.
  Eigen::MatrixXd gamma = (la + lb).array() - ll;
  gamma = gamma.array().exp();
  for (Eigen::Index t = 0; t < T; ++t) gamma.col(t) /= gamma.col(t).sum();
  out.state_posteriors = gamma.transpose();
  // Σ_t ξ_t(i,j) = Σ_t α_t(i) a_ij b_j(o_{t+1}) β_{t+1}(j) / P(O | λ) (eq. 37).
  // Each ξ_t is renormalised to sum 1, like γ_t: with |log P(O)| ~ 1e5 the rounding of
  // log α + log β - log P(O) would otherwise add up over the frames.
  out.transition_counts = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd xi_t(N, N);
  for (Eigen::Index t = 0; with_transition_counts && t + 1 < T; ++t) {
    next = le.col(t + 1) + lb.col(t + 1);
    for (Eigen::Index j = 0; j < N; ++j)
      for (Eigen::Index i = 0; i < N; ++i) {
        const double v = la(i, t) + log_a(i, j) + next[j] - ll;
        xi_t(i, j) = v == kLogZero ? 0.0 : std::exp(v);
      }
    out.transition_counts += xi_t / xi_t.sum();
  }
  out.log_likelihood = ll;
  return out;
}

}  // namespace

Result<ForwardBackward> forward_backward_log(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                             const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition) {
  return log_domain(log_emission, initial, transition, true);
}

Result<ForwardBackward> forward_backward_log_posteriors(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                        const Eigen::VectorXd& initial,
                                                        const Eigen::MatrixXd& transition) {
  return log_domain(log_emission, initial, transition, false);
}

namespace {

#if AVHMM_AVX2_KERNEL
// The portable loop below with the rows in V registers of four (the last one masked), held
// there over all columns: per row the same products and sums in the same order, each
// rounded once (no FMA), so the same bits on any CPU; only fewer instructions and no
// store-to-load chain through out. Chosen by the CPU, not by ProjectionKernel, for that reason.
// The matrix is finite (a validated model's transition probabilities), so a zero of v
// adds +0 · finite = +0, which leaves every sum as the portable loop's skip does.
template <int V>
__attribute__((target("avx2"))) void multiply_by_columns_avx2(const double* matrix, Eigen::Index n,
                                                             Eigen::Index cols, const double* v, double* out) {
  __m256d acc[V];
  for (int r = 0; r < V; ++r) acc[r] = _mm256_setzero_pd();
  const long long tail = static_cast<long long>(n) - 4 * (V - 1);  // 1…4 rows in the last register
  const __m256i mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(tail), _mm256_setr_epi64x(0, 1, 2, 3));
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double* column = matrix + j * n;  // x = 0 adds +0: no branch (the matrix is finite)
    const __m256d xv = _mm256_set1_pd(v[j]);
    for (int r = 0; r + 1 < V; ++r)
      acc[r] = _mm256_add_pd(acc[r], _mm256_mul_pd(xv, _mm256_loadu_pd(column + 4 * r)));
    acc[V - 1] = _mm256_add_pd(acc[V - 1], _mm256_mul_pd(xv, _mm256_maskload_pd(column + 4 * (V - 1), mask)));
  }
  for (int r = 0; r + 1 < V; ++r) _mm256_storeu_pd(out + 4 * r, acc[r]);
  _mm256_maskstore_pd(out + 4 * (V - 1), mask, acc[V - 1]);
}
#endif

// out = matrix · v [N], column by column, skipping v's zeros. At N ≈ 2–20 Eigen's general
// GEMV spends more on blocking than on the products; this loop vectorises over the rows.
void multiply_by_columns(const Eigen::MatrixXd& matrix, const double* v, double* out) {
  const Eigen::Index n = matrix.rows();
#if AVHMM_AVX2_KERNEL
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && n >= 1 && n <= 24) {
    switch ((n + 3) / 4) {
      case 1: return multiply_by_columns_avx2<1>(matrix.data(), n, matrix.cols(), v, out);
      case 2: return multiply_by_columns_avx2<2>(matrix.data(), n, matrix.cols(), v, out);
      case 3: return multiply_by_columns_avx2<3>(matrix.data(), n, matrix.cols(), v, out);
      case 4: return multiply_by_columns_avx2<4>(matrix.data(), n, matrix.cols(), v, out);
      case 5: return multiply_by_columns_avx2<5>(matrix.data(), n, matrix.cols(), v, out);
      default: return multiply_by_columns_avx2<6>(matrix.data(), n, matrix.cols(), v, out);
    }
  }
#endif
  for (Eigen::Index i = 0; i < n; ++i) out[i] = 0;
  for (Eigen::Index j = 0; j < matrix.cols(); ++j) {
    const double x = v[j];
    if (x == 0) continue;
    const double* column = matrix.data() + j * n;
    for (Eigen::Index i = 0; i < n; ++i) out[i] += x * column[i];
  }
}

// shape · exp(d) for d = offset − m_t ≤ 0: exp(0) is the frame's best state, and below
// kExpUnderflow exp is 0 anyway (no call to exp for either).
inline double linear_emission(double d, double shape) {
  if (d == 0) return shape;
  return d > kExpUnderflow ? std::exp(d) * shape : 0.0;
}

// The states that hold probability exactly (not in double precision): forward, S_t = {j :
// b_j(o_t) > 0 and a_ij > 0 for some i in S_{t-1}}; backward, the mirror image. A rescue
// gives up the states whose scaled value is 0; that is exact only when they are outside the
// support (the transitions rule them out), not when they merely underflowed. As bit masks,
// so N <= 64; beyond that every rescue is refused (the caller then uses the log domain).
class StateSupport {
 public:
  // State i's mask: {j : matrix(j, i) > 0}. Aᵀ gives successors (forward), A predecessors.
  explicit StateSupport(const Eigen::MatrixXd& matrix) : usable_(matrix.rows() <= 64) {
    if (!usable_) return;
    for (Eigen::Index i = 0; i < matrix.cols(); ++i) {
      std::uint64_t mask = 0;
      for (Eigen::Index j = 0; j < matrix.rows(); ++j)
        if (matrix(j, i) > 0) mask |= std::uint64_t{1} << j;
      neighbours_[static_cast<size_t>(i)] = mask;
    }
  }
  bool usable() const { return usable_; }
  // The states reachable in one step from `from` (forward) or leading into it (backward).
  std::uint64_t step(std::uint64_t from) const {
    std::uint64_t out = 0;
    for (size_t i = 0; from != 0; ++i, from >>= 1)
      if (from & 1) out |= neighbours_[i];
    return out;
  }
  // The states whose values are > 0.
  static std::uint64_t positive(const double* values, Eigen::Index n) {
    std::uint64_t mask = 0;
    for (Eigen::Index j = 0; j < n; ++j)
      if (values[j] > 0) mask |= std::uint64_t{1} << j;
    return mask;
  }

 private:
  bool usable_;
  std::array<std::uint64_t, 64> neighbours_{};
};

Status lost_to_underflow(const char* pass, Eigen::Index t) {
  return Status::Error(std::string("forward_backward_scaled: the ") + pass + " pass at frame " + std::to_string(t) +
                       " needs states whose scaled probability underflowed to 0 (not ruled out by the transitions); "
                       "use forward_backward_log (log-domain) instead");
}

Status underflow_at(Eigen::Index t, double c) {
  return Status::Error("forward_backward_scaled: scale factor underflowed at frame " + std::to_string(t) +
                       " (c_t = " + std::to_string(c) +
                       "): the sequence is too improbable for scaled recursions; use "
                       "forward_backward_log (log-domain) instead");
}

// The underflow certificate. Scaled recursions lose to underflow only what falls below the
// smallest double d (denorm_min): in units of the frame's normalised α̂, at most
//   forward   ε_f(t) = ((N·max_j b_j(t) + 1)·d) / c_t + d
// (α̂_{t-1}(i) a_ij terms of the prediction, the product with b, the division by c_t), and
// of the backward pass's β̂_t, ε_b(t) = (N + 1)·d / s_t + d (s_t its normaliser; 1 with the
// forward factors). Taking mass ε from (t, j) changes every posterior by at most the weight
// of the paths through it, ε·β̂_t(j) / Σ_k α̂_t(k) β̂_t(k) (resp. ε·α̂_t(j) / …), so
//   C = Σ_t (ε_f(t)·Σ_j β̂_t(j) + ε_b(t)·Σ_j α̂_t(j)) / Σ_k α̂_t(k) β̂_t(k)
// bounds how far γ and ξ/P can be from the exact ones. Ordinary sequences give C ~ 1e-300;
// C > kPosteriorTolerance is a state lost to underflow that the other pass favours, and
// the caller must use the log domain (the case the support masks cannot see).
constexpr double kPosteriorTolerance = 1e-12;
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();

double forward_loss(Eigen::Index n, double max_emission, double scale) {
  return (static_cast<double>(n) * std::max(1.0, max_emission) + 1) * kDenormMin / scale + kDenormMin;
}
// `normaliser`: the backward pass's s_t, or 1 where β̂ takes the forward factors instead.
double backward_loss(Eigen::Index n, double normaliser) {
  return (static_cast<double>(n) + 1) * kDenormMin / normaliser + kDenormMin;
}

Status certificate_exceeded(double bound) {
  return Status::Error("forward_backward_scaled: underflow may have moved up to " + std::to_string(bound) +
                       " of the posterior mass (a state lost in one pass that the other favours); use "
                       "forward_backward_log (log-domain) instead");
}

// The forward pass of both scaled versions: α̂_t = α_t / Π_{s<=t} c_s, Σ_j α̂_t(j) = 1, on
// emissions b_j(o_t) = shape(j,t) · exp(offset(j,t)). Each frame is made linear relative to
// m_t = max_j offset(j,t) into linear [N, T] (what the backward pass then uses). Where that
// underflows — the states the frame favours are ruled out by the transitions — the frame is
// redone relative to max_j offset(j,t) + log p_t(j), p_t the predicted distribution, which
// makes c_t ≥ the shape of that state (≥ 1 for a max-shifted mixture). Every buffer must be sized; m [T] receives the m_t used,
// lost [T] the forward loss bound ε_f(t) of the certificate above.
Status scaled_forward(const Eigen::Ref<const Eigen::MatrixXd>& shape, const Eigen::Ref<const Eigen::MatrixXd>& offset,
                      const Eigen::VectorXd& initial, const Eigen::MatrixXd& at, Eigen::MatrixXd& linear,
                      Eigen::MatrixXd& alpha, Eigen::VectorXd& scale, Eigen::VectorXd& m, Eigen::VectorXd& predicted,
                      Eigen::VectorXd& lost) {
  const Eigen::Index n = shape.rows();
  const StateSupport support(at);
  std::uint64_t reachable = 0;  // S_t
  for (Eigen::Index t = 0; t < shape.cols(); ++t) {
    const double* o = offset.data() + t * offset.outerStride();
    const double* h = shape.data() + t * shape.outerStride();
    if (support.usable()) {
      reachable = StateSupport::positive(h, n) & (t == 0 ? StateSupport::positive(initial.data(), n) : support.step(reachable));
    }
    if (t > 0) multiply_by_columns(at, &alpha(0, t - 1), predicted.data());
    else predicted = initial;
    double* b = &linear(0, t);
    double* a = &alpha(0, t);
    double mt = kLogZero;
    for (Eigen::Index j = 0; j < n; ++j) mt = std::max(mt, o[j]);
    if (mt == kLogZero) {
      return Status::Error("forward_backward_scaled: frame " + std::to_string(t) +
                           " has zero likelihood in every state (the sequence has zero probability)");
    }
    double sum = 0, max_b = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      b[j] = linear_emission(o[j] - mt, h[j]);
      a[j] = predicted[j] * b[j];
      sum += a[j];
      max_b = std::max(max_b, b[j]);
    }
    if (!(sum >= std::numeric_limits<double>::min()) && std::isfinite(sum)) {
      // Re-shifting gives up the states that predict 0. Exact if the transitions rule them
      // out; if they only underflowed, the frame that favours them by more than double's
      // range says their true value may dominate, and only the log domain has it.
      if (!support.usable() || (reachable & ~StateSupport::positive(predicted.data(), n)) != 0) {
        return lost_to_underflow("forward", t);
      }
      double rescue = kLogZero;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (predicted[j] > 0 && h[j] > 0) rescue = std::max(rescue, o[j] + std::log(predicted[j]));
      }
      if (rescue == kLogZero) {
        return Status::Error("forward_backward_scaled: frame " + std::to_string(t) +
                             " has zero likelihood in every state the transitions allow (the sequence has zero probability)");
      }
      // Then linear_j ≤ shape_j / p_j; states the transitions rule out (p_j = 0) get 0,
      // which changes no posterior: no state with α̂_{t-1} > 0 leads to them.
      mt = rescue;
      sum = 0;
      max_b = 0;
      for (Eigen::Index j = 0; j < n; ++j) {
        b[j] = predicted[j] > 0 ? std::exp(o[j] - mt) * h[j] : 0.0;
        a[j] = predicted[j] * b[j];
        sum += a[j];
        max_b = std::max(max_b, b[j]);
      }
    }
    m[t] = mt;
    scale[t] = sum;
    if (!(sum >= std::numeric_limits<double>::min()) || !std::isfinite(sum)) return underflow_at(t, sum);
    for (Eigen::Index j = 0; j < n; ++j) a[j] /= sum;
    lost[t] = forward_loss(n, max_b, sum);
  }
  return Status::Ok();
}

}  // namespace

namespace {

Status scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission, const Eigen::VectorXd& initial,
              const Eigen::MatrixXd& transition, const Eigen::MatrixXd* dropped, ScaledScratch& w,
              ForwardBackward* out) {
  AVHMM_RETURN_IF_ERROR(check_inputs("forward_backward_scaled", log_emission, initial, transition));
  if (dropped != nullptr && (dropped->rows() != log_emission.rows() || dropped->cols() != log_emission.cols()))
    return Status::Error("forward_backward_scaled: dropped is " + std::to_string(dropped->rows()) + "x" +
                         std::to_string(dropped->cols()) + ", expected the log_emission's " +
                         std::to_string(log_emission.rows()) + "x" + std::to_string(log_emission.cols()));
  const Eigen::Index T = log_emission.rows(), N = initial.size();
  w.offset = log_emission.transpose();  // [N, T]
  w.shape = (w.offset.array() > kLogZero).cast<double>();
  w.transition_transposed = transition.transpose();
  const Eigen::MatrixXd& offset = w.offset;
  const Eigen::MatrixXd& at = w.transition_transposed;
  Eigen::MatrixXd &b = w.linear, &alpha = w.alpha, &beta = w.beta;  // b: b_j(o_t) / exp(m_t)
  b.resize(N, T);
  alpha.resize(N, T);
  beta.resize(N, T);
  Eigen::VectorXd &scale = w.scale, &frame_offset = w.frame_offset, &predicted = w.predicted, &lost = w.lost;
  scale.resize(T);
  frame_offset.resize(T);
  predicted.resize(N);
  lost.resize(T);
  AVHMM_RETURN_IF_ERROR(scaled_forward(w.shape, offset, initial, at, b, alpha, scale, frame_offset, predicted, lost));
  // Backward with the same scale factors: β̂_t = A (b_{t+1} ∘ β̂_{t+1}) / c_{t+1}.
  beta.col(T - 1).setOnes();
  Eigen::MatrixXd& weighted = w.weighted;  // b_t ∘ β̂_t / c_t [N, T], reused for ξ
  weighted.resize(N, T);
  weighted.col(T - 1) = b.col(T - 1) / scale[T - 1];
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    multiply_by_columns(transition, &weighted(0, t + 1), &beta(0, t));
    weighted.col(t) = b.col(t).cwiseProduct(beta.col(t)) / scale[t];
  }
  Eigen::MatrixXd& gamma = w.gamma;
  gamma = alpha.cwiseProduct(beta);
  const double unnormalised_loss = backward_loss(N, 1.0);  // β̂ carries the forward factors
  double certificate = 0;
  for (Eigen::Index t = 0; t < T; ++t) {
    const double s = gamma.col(t).sum();
    if (!(s > 0) || !std::isfinite(s)) return underflow_at(t, s);
    gamma.col(t) /= s;
    certificate += (lost[t] * beta.col(t).sum() + (t + 1 < T ? unnormalised_loss : 0.0)) / s;
    if (dropped != nullptr && dropped->row(t).maxCoeff() > kLogZero) {
      // The pruned mass, in α̂ units: p̂_t(j) δ_t(j) e^-m_t / c_t for each state.
      if (t > 0) multiply_by_columns(at, &alpha(0, t - 1), predicted.data());
      else predicted = initial;
      double moved = 0;
      for (Eigen::Index j = 0; j < N; ++j) {
        const double d = (*dropped)(t, j) - frame_offset[t];
        if (d > kExpUnderflow) moved += predicted[j] * std::exp(d) * beta(j, t);
      }
      certificate += moved / (scale[t] * s);
    }
  }
  if (!(certificate <= kPosteriorTolerance)) return certificate_exceeded(certificate);
  out->state_posteriors = gamma.transpose();
  // Σ_t ξ_t = A ∘ (Σ_t α̂_t (b_{t+1} ∘ β̂_{t+1} / c_{t+1})ᵀ): one matrix product.
  if (T > 1)
    out->transition_counts =
        transition.cwiseProduct(alpha.leftCols(T - 1) * weighted.rightCols(T - 1).transpose());
  else
    out->transition_counts = Eigen::MatrixXd::Zero(N, N);
  if (!out->transition_counts.allFinite()) return underflow_at(T - 1, 0.0);
  out->log_likelihood = scale.array().log().sum() + frame_offset.sum();
  return Status::Ok();
}

Result<ForwardBackward> scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission, const Eigen::VectorXd& initial,
                               const Eigen::MatrixXd& transition, const Eigen::MatrixXd* dropped) {
  ScaledScratch scratch;
  ForwardBackward out;
  AVHMM_RETURN_IF_ERROR(scaled(log_emission, initial, transition, dropped, scratch, &out));
  return out;
}

}  // namespace

Result<ForwardBackward> forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                const Eigen::VectorXd& initial,
                                                const Eigen::MatrixXd& transition) {
  return scaled(log_emission, initial, transition, nullptr);
}

Result<ForwardBackward> forward_backward_scaled_pruned(const Eigen::Ref<const Eigen::MatrixXd>& log_emission,
                                                       const Eigen::VectorXd& initial,
                                                       const Eigen::MatrixXd& transition,
                                                       const Eigen::MatrixXd& dropped) {
  return scaled(log_emission, initial, transition, &dropped);
}

Status forward_backward_scaled(const Eigen::Ref<const Eigen::MatrixXd>& log_emission, const Eigen::VectorXd& initial,
                               const Eigen::MatrixXd& transition, const Eigen::MatrixXd* dropped,
                               ScaledScratch* scratch, ForwardBackward* out) {
  assert(scratch != nullptr && out != nullptr);
  return scaled(log_emission, initial, transition, dropped, *scratch, out);
}

Status forward_backward_scaled_emissions(const Eigen::Ref<const Eigen::MatrixXd>& shape,
                                         const Eigen::Ref<const Eigen::MatrixXd>& offset,
                                         const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition,
                                         ScaledRecursions& out) {
  const Eigen::Index T = shape.cols(), N = shape.rows();
  if (T == 0 || N != initial.size() || transition.rows() != N || transition.cols() != N || offset.rows() != N ||
      offset.cols() != T) {
    return Status::Error("forward_backward_scaled: emissions are " + std::to_string(N) + "x" + std::to_string(T) +
                         " with " + std::to_string(offset.rows()) + "x" + std::to_string(offset.cols()) +
                         " offsets, expected N = " + std::to_string(initial.size()) +
                         " rows (N from initial, transition N x N) and T >= 1");
  }
  out.linear.resize(N, T);
  out.alpha.resize(N, T);
  out.scale.resize(T);
  out.frame_offset.resize(T);
  out.beta.resize(N);
  out.beta_next.resize(N);
  out.next.resize(N);
  out.state_posteriors.resize(N, T);
  out.transition_transposed = transition.transpose();
  out.lost.resize(T);
  AVHMM_RETURN_IF_ERROR(scaled_forward(shape, offset, initial, out.transition_transposed, out.linear, out.alpha,
                                       out.scale, out.frame_offset, out.next, out.lost));
  // Backward normalised by its own sum: β̂_t ∝ A (b_{t+1} ∘ β̂_{t+1}). With the forward
  // factors instead (forward_backward_scaled) β̂ overflows for a state the forward pass made
  // nearly impossible and the future makes likely; γ only needs β up to a factor per frame.
  // Both α̂_t and β̂_t sum to 1 here, so the certificate's frame term is (ε_f + ε_b) / Σ α̂β̂.
  double certificate = 0;
  auto gamma_of = [&](Eigen::Index t, double beta_loss) -> Status {
    double* gamma = &out.state_posteriors(0, t);
    const double* a = &out.alpha(0, t);
    const double* b = out.beta.data();
    double s = 0;
    for (Eigen::Index j = 0; j < N; ++j) {
      gamma[j] = a[j] * b[j];
      s += gamma[j];
    }
    if (!(s > 0) || !std::isfinite(s)) return underflow_at(t, s);
    for (Eigen::Index j = 0; j < N; ++j) gamma[j] /= s;
    certificate += (out.lost[t] + beta_loss) / s;
    return Status::Ok();
  };
  out.beta.setConstant(1.0 / static_cast<double>(N));
  AVHMM_RETURN_IF_ERROR(gamma_of(T - 1, 0.0));
  const StateSupport support(transition);
  std::uint64_t continuing = N < 64 ? (std::uint64_t{1} << N) - 1 : ~std::uint64_t{0};  // B_{t+1}
  for (Eigen::Index t = T - 2; t >= 0; --t) {
    const double* b = &out.linear(0, t + 1);
    for (Eigen::Index j = 0; j < N; ++j) out.next[j] = b[j] * out.beta[j];
    multiply_by_columns(transition, out.next.data(), out.beta_next.data());
    out.beta.swap(out.beta_next);  // beta_next: β̂_{t+1}, for the rescue
    double s = out.beta.sum();
    const std::uint64_t emitting = StateSupport::positive(shape.data() + (t + 1) * shape.outerStride(), N);
    if (!(s >= std::numeric_limits<double>::min()) && std::isfinite(s)) {
      if (!support.usable() || (continuing & emitting & ~StateSupport::positive(out.beta_next.data(), N)) != 0) {
        return lost_to_underflow("backward", t);  // as in the forward pass
      }
      // The mirror image of the forward rescue: the future favours states the frame t+1
      // makes unlikely. Re-shift frame t+1 by max_j offset + log β̂_{t+1}(j) (any per-frame
      // factor cancels in the normalisation), so the largest term is its shape.
      double rescue = kLogZero;
      for (Eigen::Index j = 0; j < N; ++j) {
        if (out.beta_next[j] > 0 && shape(j, t + 1) > 0) rescue = std::max(rescue, offset(j, t + 1) + std::log(out.beta_next[j]));
      }
      for (Eigen::Index j = 0; j < N && rescue > kLogZero; ++j) {
        const bool possible = out.beta_next[j] > 0 && shape(j, t + 1) > 0;
        out.next[j] = possible ? std::exp(offset(j, t + 1) + std::log(out.beta_next[j]) - rescue) * shape(j, t + 1) : 0.0;
      }
      multiply_by_columns(transition, out.next.data(), out.beta.data());
      s = out.beta.sum();
    }
    if (!(s >= std::numeric_limits<double>::min()) || !std::isfinite(s)) return underflow_at(t, s);
    for (Eigen::Index j = 0; j < N; ++j) out.beta[j] /= s;
    if (support.usable()) continuing = support.step(continuing & emitting);
    AVHMM_RETURN_IF_ERROR(gamma_of(t, backward_loss(N, s)));
  }
  if (!(certificate <= kPosteriorTolerance)) return certificate_exceeded(certificate);
  out.log_likelihood = out.scale.array().log().sum() + out.frame_offset.sum();
  return Status::Ok();
}

}  // namespace avhmm
