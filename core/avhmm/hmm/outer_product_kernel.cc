#include "avhmm/hmm/outer_product_kernel.h"

#include <cassert>

#include "avhmm/hmm/avx2_kernel.h"

namespace avhmm {
namespace {

constexpr int kRows = 8, kColumns = 4;

struct Views {
  const double* w;  // W(i, t) at w[t * w_stride + i]
  Eigen::Index w_stride, frames;
  double* c;  // C(i, j) at c[j * c_stride + i]
  Eigen::Index c_stride;
  int dim;
};

void outer_products_portable(const Views& v) {
  for (int j0 = 0; j0 < v.dim; j0 += kColumns) {
    for (int i0 = j0; i0 < v.dim; i0 += kRows) {
      double acc[kColumns][kRows];
      for (int c = 0; c < kColumns; ++c)
        for (int r = 0; r < kRows; ++r) acc[c][r] = v.c[(j0 + c) * v.c_stride + i0 + r];
      for (Eigen::Index t = 0; t < v.frames; ++t) {
        const double* w = v.w + t * v.w_stride;
        for (int c = 0; c < kColumns; ++c)
          for (int r = 0; r < kRows; ++r) acc[c][r] += w[i0 + r] * w[j0 + c];
      }
      for (int c = 0; c < kColumns; ++c)
        for (int r = 0; r < kRows; ++r) v.c[(j0 + c) * v.c_stride + i0 + r] = acc[c][r];
    }
  }
}

#if AVHMM_AVX2_KERNEL

// Eight independent FMA chains per block (4 columns × 2 registers of rows).
__attribute__((target("avx2,fma"))) void outer_products_avx2(const Views& v) {
  for (int j0 = 0; j0 < v.dim; j0 += kColumns) {
    for (int i0 = j0; i0 < v.dim; i0 += kRows) {
      __m256d acc[kColumns][2];
      for (int c = 0; c < kColumns; ++c) {
        acc[c][0] = _mm256_loadu_pd(v.c + (j0 + c) * v.c_stride + i0);
        acc[c][1] = _mm256_loadu_pd(v.c + (j0 + c) * v.c_stride + i0 + 4);
      }
      for (Eigen::Index t = 0; t < v.frames; ++t) {
        const double* w = v.w + t * v.w_stride;
        const __m256d r0 = _mm256_loadu_pd(w + i0), r1 = _mm256_loadu_pd(w + i0 + 4);
        for (int c = 0; c < kColumns; ++c) {
          const __m256d x = _mm256_broadcast_sd(w + j0 + c);
          acc[c][0] = _mm256_fmadd_pd(r0, x, acc[c][0]);
          acc[c][1] = _mm256_fmadd_pd(r1, x, acc[c][1]);
        }
      }
      for (int c = 0; c < kColumns; ++c) {
        _mm256_storeu_pd(v.c + (j0 + c) * v.c_stride + i0, acc[c][0]);
        _mm256_storeu_pd(v.c + (j0 + c) * v.c_stride + i0 + 4, acc[c][1]);
      }
    }
  }
}

// Blocks of 16 rows (two 8-lane registers; 8 where 16 would pass the padded rows) × 8
// columns: sixteen chains and two row loads per eight broadcasts. Each entry gets the same
// FMAs in the same order as outer_products_avx2 gives it, so the same bits on the lower
// triangle (the few entries above the diagonal that the diagonal blocks fill differ; callers
// ignore them). Columns reach round_up(D, 8) ≤ outer_product_padded_rows(D).
template <int kRowRegisters>
__attribute__((target("avx512f,avx2,fma"))) inline void outer_block_avx512(const Views& v, int i0, int j0) {
  constexpr int kWide = 8;
  __m512d acc[kWide][kRowRegisters];
  for (int c = 0; c < kWide; ++c)
    for (int h = 0; h < kRowRegisters; ++h) acc[c][h] = _mm512_loadu_pd(v.c + (j0 + c) * v.c_stride + i0 + 8 * h);
  for (Eigen::Index t = 0; t < v.frames; ++t) {
    const double* w = v.w + t * v.w_stride;
    __m512d r[kRowRegisters];
    for (int h = 0; h < kRowRegisters; ++h) r[h] = _mm512_loadu_pd(w + i0 + 8 * h);
    for (int c = 0; c < kWide; ++c) {
      const __m512d x = _mm512_set1_pd(w[j0 + c]);
      for (int h = 0; h < kRowRegisters; ++h) acc[c][h] = _mm512_fmadd_pd(r[h], x, acc[c][h]);
    }
  }
  for (int c = 0; c < kWide; ++c)
    for (int h = 0; h < kRowRegisters; ++h) _mm512_storeu_pd(v.c + (j0 + c) * v.c_stride + i0 + 8 * h, acc[c][h]);
}

__attribute__((target("avx512f,avx2,fma"))) void outer_products_avx512(const Views& v) {
  const int padded = outer_product_padded_rows(v.dim);
  for (int j0 = 0; j0 < v.dim; j0 += 8) {
    int i0 = j0;
    for (; i0 + 16 <= padded && i0 < v.dim; i0 += 16) outer_block_avx512<2>(v, i0, j0);
    for (; i0 < v.dim; i0 += 8) outer_block_avx512<1>(v, i0, j0);
  }
}

#endif  // AVHMM_AVX2_KERNEL

}  // namespace

int outer_product_padded_rows(int dim) { return (dim + kColumns - 1) / kColumns * kColumns + kColumns; }

void add_outer_products(const Eigen::Ref<const Eigen::MatrixXd>& W, Eigen::Ref<Eigen::MatrixXd> C, int dim,
                        ProjectionKernel kernel) {
  const int padded = outer_product_padded_rows(dim);
  assert(W.rows() == padded && C.rows() == padded && C.cols() == padded);
  assert(projection_kernel_supported(kernel));
  (void)padded;
  const Views v{W.data(), W.outerStride(), W.cols(), C.data(), C.outerStride(), dim};
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx512) {
    outer_products_avx512(v);
    return;
  }
  if (kernel == ProjectionKernel::kAvx2Fma) {
    outer_products_avx2(v);
    return;
  }
#endif
  (void)kernel;
  outer_products_portable(v);
}

}  // namespace avhmm
