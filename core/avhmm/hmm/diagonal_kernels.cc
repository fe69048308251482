#include "avhmm/hmm/diagonal_kernels.h"

#include <algorithm>
#include <cassert>

#include "avhmm/hmm/avx2_kernel.h"

namespace avhmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
constexpr int kGroup = 4;  // components per block of the density kernel

int padded_components(int k) { return (k + kGroup - 1) / kGroup * kGroup; }

// Raw views, so that the AVX2 bodies touch only memory and intrinsics (an out-of-line
// Eigen helper compiled for AVX2 could be picked by the linker for other callers).
struct DensityViews {
  const double* packed;
  const double* constant;
  int num_components, padded, dim;
  const double* frames;  // frames(t, d) at frames[d * frames_stride + t]
  Eigen::Index frames_stride;
  double* out;  // out(t, k) at out[k * out_stride + t]
  Eigen::Index out_stride;
};

// F frames from t0 against components k0 … k0+3: acc += a x², then acc += b x, d ascending.
template <int F>
void densities_portable(const DensityViews& v, Eigen::Index t0, int k0) {
  double acc[kGroup][F] = {};
  for (int d = 0; d < v.dim; ++d) {
    const double* x = v.frames + d * v.frames_stride + t0;
    const double* a = v.packed + (2 * d) * v.padded + k0;
    const double* b = a + v.padded;
    double square[F];
    for (int f = 0; f < F; ++f) square[f] = x[f] * x[f];
    for (int r = 0; r < kGroup; ++r) {
      for (int f = 0; f < F; ++f) {
        acc[r][f] += a[r] * square[f];
        acc[r][f] += b[r] * x[f];
      }
    }
  }
  for (int r = 0; r < kGroup && k0 + r < v.num_components; ++r)
    for (int f = 0; f < F; ++f) v.out[(k0 + r) * v.out_stride + t0 + f] = acc[r][f] + v.constant[k0 + r];
}

void densities_portable_all(const DensityViews& v, Eigen::Index num_frames) {
  constexpr int kTile = 4;
  for (int k0 = 0; k0 < v.num_components; k0 += kGroup) {
    Eigen::Index t = 0;
    for (; t + kTile <= num_frames; t += kTile) densities_portable<kTile>(v, t, k0);
    for (; t < num_frames; ++t) densities_portable<1>(v, t, k0);
  }
}

// Raw views of the accumulation's arguments (see DensityViews).
struct AccumulationViews {
  const Eigen::Index* row_start;
  const int* component;
  const double* gamma;
  Eigen::Index num_frames;
  const double* frames;  // x_t(d) at frames[t * frames_stride + d]
  Eigen::Index frames_stride;
  int dim, k_begin, k_end;
  double* sums;  // component k's [Σγx, Σγx²] at sums[k * sums_stride …]
  Eigen::Index sums_stride;
  double* occupancy;
  long* counts;
};

void accumulate_portable(const AccumulationViews& v) {
  for (Eigen::Index t = 0; t < v.num_frames; ++t) {
    const double* x = v.frames + t * v.frames_stride;
    for (Eigen::Index i = v.row_start[t]; i < v.row_start[t + 1]; ++i) {
      const int k = v.component[i];
      if (k < v.k_begin || k >= v.k_end) continue;
      const double g = v.gamma[i];
      v.occupancy[k] += g;
      ++v.counts[k];
      double* first = v.sums + k * v.sums_stride;
      double* second = first + v.dim;
      for (int d = 0; d < v.dim; ++d) first[d] += g * x[d];
      for (int d = 0; d < v.dim; ++d) second[d] += g * (x[d] * x[d]);
    }
  }
}

#if AVHMM_AVX2_KERNEL

// Eight frames (two registers) against four components: eight independent FMA chains.
__attribute__((target("avx2,fma"))) void densities_tile_avx2(const DensityViews& v, Eigen::Index t0, int k0) {
  __m256d acc[kGroup][2];
  for (int r = 0; r < kGroup; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_pd();
  for (int d = 0; d < v.dim; ++d) {
    const double* x = v.frames + d * v.frames_stride + t0;
    const double* a = v.packed + (2 * d) * v.padded + k0;
    const double* b = a + v.padded;
    const __m256d x0 = _mm256_loadu_pd(x), x1 = _mm256_loadu_pd(x + 4);
    const __m256d s0 = _mm256_mul_pd(x0, x0), s1 = _mm256_mul_pd(x1, x1);
    for (int r = 0; r < kGroup; ++r) {
      const __m256d ar = _mm256_broadcast_sd(a + r), br = _mm256_broadcast_sd(b + r);
      acc[r][0] = _mm256_fmadd_pd(br, x0, _mm256_fmadd_pd(ar, s0, acc[r][0]));
      acc[r][1] = _mm256_fmadd_pd(br, x1, _mm256_fmadd_pd(ar, s1, acc[r][1]));
    }
  }
  for (int r = 0; r < kGroup && k0 + r < v.num_components; ++r) {
    const __m256d c = _mm256_set1_pd(v.constant[k0 + r]);
    double* o = v.out + (k0 + r) * v.out_stride + t0;
    _mm256_storeu_pd(o, _mm256_add_pd(acc[r][0], c));
    _mm256_storeu_pd(o + 4, _mm256_add_pd(acc[r][1], c));
  }
}

// One frame: the same chain per component as a tile's lane.
__attribute__((target("avx2,fma"))) void densities_frame_avx2(const DensityViews& v, Eigen::Index t, int k0) {
  __m256d acc = _mm256_setzero_pd();  // four components
  for (int d = 0; d < v.dim; ++d) {
    const double xd = v.frames[d * v.frames_stride + t];
    const __m256d x = _mm256_set1_pd(xd), s = _mm256_set1_pd(xd * xd);
    const double* a = v.packed + (2 * d) * v.padded + k0;
    acc = _mm256_fmadd_pd(_mm256_loadu_pd(a + v.padded), x, _mm256_fmadd_pd(_mm256_loadu_pd(a), s, acc));
  }
  alignas(32) double out[kGroup];
  _mm256_store_pd(out, acc);
  for (int r = 0; r < kGroup && k0 + r < v.num_components; ++r)
    v.out[(k0 + r) * v.out_stride + t] = out[r] + v.constant[k0 + r];
}

__attribute__((target("avx2,fma"))) void densities_avx2_all(const DensityViews& v, Eigen::Index num_frames) {
  for (int k0 = 0; k0 < v.num_components; k0 += kGroup) {
    Eigen::Index t = 0;
    for (; t + 8 <= num_frames; t += 8) densities_tile_avx2(v, t, k0);
    for (; t < num_frames; ++t) densities_frame_avx2(v, t, k0);
  }
}

// Sixteen frames (two 8-lane registers) against four components: densities_tile_avx2's
// operations lane for lane (the same bits), twice the frames per instruction.
__attribute__((target("avx512f,avx2,fma"))) void densities_tile_avx512(const DensityViews& v, Eigen::Index t0,
                                                                       int k0) {
  __m512d acc[kGroup][2];
  for (int r = 0; r < kGroup; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_pd();
  for (int d = 0; d < v.dim; ++d) {
    const double* x = v.frames + d * v.frames_stride + t0;
    const double* a = v.packed + (2 * d) * v.padded + k0;
    const double* b = a + v.padded;
    const __m512d x0 = _mm512_loadu_pd(x), x1 = _mm512_loadu_pd(x + 8);
    const __m512d s0 = _mm512_mul_pd(x0, x0), s1 = _mm512_mul_pd(x1, x1);
    for (int r = 0; r < kGroup; ++r) {
      const __m512d ar = _mm512_set1_pd(a[r]), br = _mm512_set1_pd(b[r]);
      acc[r][0] = _mm512_fmadd_pd(br, x0, _mm512_fmadd_pd(ar, s0, acc[r][0]));
      acc[r][1] = _mm512_fmadd_pd(br, x1, _mm512_fmadd_pd(ar, s1, acc[r][1]));
    }
  }
  for (int r = 0; r < kGroup && k0 + r < v.num_components; ++r) {
    const __m512d c = _mm512_set1_pd(v.constant[k0 + r]);
    double* o = v.out + (k0 + r) * v.out_stride + t0;
    _mm512_storeu_pd(o, _mm512_add_pd(acc[r][0], c));
    _mm512_storeu_pd(o + 8, _mm512_add_pd(acc[r][1], c));
  }
}

__attribute__((target("avx512f,avx2,fma"))) void densities_avx512_all(const DensityViews& v,
                                                                      Eigen::Index num_frames) {
  for (int k0 = 0; k0 < v.num_components; k0 += kGroup) {
    Eigen::Index t = 0;
    for (; t + 16 <= num_frames; t += 16) densities_tile_avx512(v, t, k0);
    for (; t + 8 <= num_frames; t += 8) densities_tile_avx2(v, t, k0);
    for (; t < num_frames; ++t) densities_frame_avx2(v, t, k0);
  }
}

// The portable body's operations with FMA: s = fma(g, x, s), then s = fma(g, x·x, s).
__attribute__((target("avx2,fma"))) void accumulate_avx2(const AccumulationViews& v) {
  for (Eigen::Index t = 0; t < v.num_frames; ++t) {
    const double* x = v.frames + t * v.frames_stride;
    for (Eigen::Index i = v.row_start[t]; i < v.row_start[t + 1]; ++i) {
      const int k = v.component[i];
      if (k < v.k_begin || k >= v.k_end) continue;
      const double g = v.gamma[i];
      v.occupancy[k] += g;
      ++v.counts[k];
      double* first = v.sums + k * v.sums_stride;
      double* second = first + v.dim;
      const __m256d gv = _mm256_set1_pd(g);
      int d = 0;
      for (; d + 4 <= v.dim; d += 4) {
        const __m256d xd = _mm256_loadu_pd(x + d);
        _mm256_storeu_pd(first + d, _mm256_fmadd_pd(gv, xd, _mm256_loadu_pd(first + d)));
        _mm256_storeu_pd(second + d, _mm256_fmadd_pd(gv, _mm256_mul_pd(xd, xd), _mm256_loadu_pd(second + d)));
      }
      for (; d < v.dim; ++d) {
        const __m128d g1 = _mm_set_sd(g), x1 = _mm_set_sd(x[d]);
        first[d] = _mm_cvtsd_f64(_mm_fmadd_sd(g1, x1, _mm_set_sd(first[d])));
        second[d] = _mm_cvtsd_f64(_mm_fmadd_sd(g1, _mm_mul_sd(x1, x1), _mm_set_sd(second[d])));
      }
    }
  }
}

#endif  // AVHMM_AVX2_KERNEL

}  // namespace

DiagonalDensityWeights make_diagonal_density_weights(const Eigen::MatrixXd& means,
                                                     const Eigen::MatrixXd& inverse_variances,
                                                     const Eigen::VectorXd& log_determinants) {
  const int K = static_cast<int>(means.rows()), D = static_cast<int>(means.cols());
  assert(inverse_variances.rows() == K && inverse_variances.cols() == D && log_determinants.size() == K);
  DiagonalDensityWeights w;
  w.num_components = K;
  w.dim = D;
  const int padded = padded_components(K);
  w.packed = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2) * D * padded);
  w.constant.resize(K);
  for (int k = 0; k < K; ++k) {
    double quadratic = 0;  // Σ_d μ²/σ²
    for (int d = 0; d < D; ++d) {
      const double iv = inverse_variances(k, d), mu = means(k, d);
      w.packed[(2 * d) * padded + k] = -0.5 * iv;
      w.packed[(2 * d + 1) * padded + k] = mu * iv;
      quadratic += mu * mu * iv;
    }
    w.constant[k] = -0.5 * (quadratic + log_determinants[k] + D * kLog2Pi);
  }
  return w;
}

void diagonal_log_densities(const DiagonalDensityWeights& weights, const Eigen::Ref<const Eigen::MatrixXd>& X,
                            Eigen::Ref<Eigen::MatrixXd> out, ProjectionKernel kernel) {
  assert(X.cols() == weights.dim && out.rows() == X.rows() && out.cols() == weights.num_components);
  assert(projection_kernel_supported(kernel));
  const DensityViews v{weights.packed.data(), weights.constant.data(), weights.num_components,
                       padded_components(weights.num_components), weights.dim, X.data(), X.outerStride(),
                       out.data(), out.outerStride()};
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx512) {
    densities_avx512_all(v, X.rows());
    return;
  }
  if (kernel == ProjectionKernel::kAvx2Fma) {
    densities_avx2_all(v, X.rows());
    return;
  }
#endif
  (void)kernel;
  densities_portable_all(v, X.rows());
}

void accumulate_posterior_moments(const SparsePosteriors& posteriors, const Eigen::Ref<const Eigen::MatrixXd>& X,
                                  int k_begin, int k_end, Eigen::Ref<Eigen::MatrixXd> sums, double* occupancy,
                                  long* frames, ProjectionKernel kernel) {
  assert(X.cols() == posteriors.num_frames() && sums.rows() == 2 * X.rows());
  assert(0 <= k_begin && k_begin <= k_end && k_end <= sums.cols());
  assert(projection_kernel_supported(kernel));
  const AccumulationViews v{posteriors.row_start.data(), posteriors.component.data(), posteriors.gamma.data(),
                            posteriors.num_frames(), X.data(), X.outerStride(), static_cast<int>(X.rows()),
                            k_begin, k_end, sums.data(), sums.outerStride(), occupancy, frames};
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx2Fma || kernel == ProjectionKernel::kAvx512) {  // memory-bound: no wider body
    accumulate_avx2(v);
    return;
  }
#endif
  (void)kernel;
  accumulate_portable(v);
}

}  // namespace avhmm
