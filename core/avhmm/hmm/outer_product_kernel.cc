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
  if (kernel == ProjectionKernel::kAvx2Fma) {
    outer_products_avx2(v);
    return;
  }
#endif
  (void)kernel;
  outer_products_portable(v);
}

}  // namespace avhmm
