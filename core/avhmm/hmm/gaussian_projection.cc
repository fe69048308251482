#include "avhmm/hmm/gaussian_projection.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <vector>

#include "avhmm/hmm/avx2_kernel.h"

namespace avhmm {
namespace {

// Rows of [L⁻¹; A] per block: each block's four accumulators share the loads of x_j.
constexpr int kRowBlock = 4;
// Frames per tile of the portable kernel (the AVX2 one has 8).
constexpr int kPortableTile = 4;

// Raw views of the arguments, so that the AVX2 kernel below touches nothing but memory and
// intrinsics: an out-of-line helper compiled for AVX2 could otherwise be picked by the
// linker for callers on CPUs without it.
struct Views {
  const double* rows;  // [padded_rows, dim] column-major
  Eigen::Index padded_rows;
  int dim;  // D
  int extra_rows;  // rows of A
  const double* mean;
  const double* frames;  // frames(t, j) at frames[j * frames_stride + t]
  Eigen::Index frames_stride;
  double* distances;  // [T]
  double* extra;  // extra(k, t) at extra[t * extra_stride + k]
  Eigen::Index extra_stride;
};

// F frames from t0: the centred frames (j-major, F per j) then each block of rows. Row i
// accumulates w_ij x_j over j ascending (w_ij = 0 above the diagonal adds +0 exactly, the
// inputs being finite); the distance accumulates the squares of rows 0..D-1 in order.
// limits (nullptr: none): after each block of distance rows, gives up (returns false,
// distances unwritten) once every frame's partial sum exceeds its limit. The check reads
// the sums and changes no arithmetic, so a tile it lets through has the unbounded bits.
template <int F>
bool project_frames_portable(const Views& v, Eigen::Index t0, double* centred, const double* limits) {
  for (int j = 0; j < v.dim; ++j) {
    const double* in = v.frames + j * v.frames_stride + t0;
    for (int f = 0; f < F; ++f) centred[j * F + f] = in[f] - v.mean[j];
  }
  double distance[F] = {};
  const int num_rows = v.dim + v.extra_rows;
  for (int i0 = 0; i0 < num_rows; i0 += kRowBlock) {
    const int last = std::min(i0 + kRowBlock - 1, v.dim - 1);
    double acc[kRowBlock][F] = {};
    for (int j = 0; j <= last; ++j) {
      const double* w = v.rows + j * v.padded_rows + i0;
      const double* x = centred + j * F;
      for (int r = 0; r < kRowBlock; ++r) {
        for (int f = 0; f < F; ++f) acc[r][f] += w[r] * x[f];
      }
    }
    for (int r = 0; r < kRowBlock; ++r) {
      const int i = i0 + r;
      if (i < v.dim) {
        for (int f = 0; f < F; ++f) distance[f] += acc[r][f] * acc[r][f];
      } else if (i < num_rows) {
        for (int f = 0; f < F; ++f) v.extra[(t0 + f) * v.extra_stride + (i - v.dim)] = acc[r][f];
      }
    }
    if (limits != nullptr && i0 < v.dim) {
      bool all_beyond = true;
      for (int f = 0; f < F; ++f) all_beyond &= distance[f] > limits[f];
      if (all_beyond) return false;
    }
  }
  for (int f = 0; f < F; ++f) v.distances[t0 + f] = distance[f];
  return true;
}

void project_portable(const Views& v, Eigen::Index num_frames) {
  constexpr int kTile = kPortableTile;
  std::vector<double> centred(static_cast<size_t>(v.dim) * (num_frames >= kTile ? kTile : 1));
  Eigen::Index t = 0;
  for (; t + kTile <= num_frames; t += kTile) project_frames_portable<kTile>(v, t, centred.data(), nullptr);
  for (; t < num_frames; ++t) project_frames_portable<1>(v, t, centred.data(), nullptr);
}

#if AVHMM_AVX2_KERNEL

// Eight frames (two registers) against four rows: eight independent FMA chains, as many
// as the FMA units' latency × throughput needs.
// limits: as in project_frames_portable.
__attribute__((target("avx2,fma"))) bool project_tile_avx2(const Views& v, Eigen::Index t0, double* centred,
                                                           const double* limits) {
  for (int j = 0; j < v.dim; ++j) {
    const double* in = v.frames + j * v.frames_stride + t0;
    const __m256d mean = _mm256_set1_pd(v.mean[j]);
    _mm256_store_pd(centred + j * 8, _mm256_sub_pd(_mm256_loadu_pd(in), mean));
    _mm256_store_pd(centred + j * 8 + 4, _mm256_sub_pd(_mm256_loadu_pd(in + 4), mean));
  }
  __m256d distance0 = _mm256_setzero_pd();
  __m256d distance1 = _mm256_setzero_pd();
  const int num_rows = v.dim + v.extra_rows;
  for (int i0 = 0; i0 < num_rows; i0 += kRowBlock) {
    const int last = std::min(i0 + kRowBlock - 1, v.dim - 1);
    __m256d acc[kRowBlock][2];
    for (int r = 0; r < kRowBlock; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_pd();
    for (int j = 0; j <= last; ++j) {
      const double* w = v.rows + j * v.padded_rows + i0;
      const __m256d x0 = _mm256_load_pd(centred + j * 8);
      const __m256d x1 = _mm256_load_pd(centred + j * 8 + 4);
      for (int r = 0; r < kRowBlock; ++r) {
        const __m256d wr = _mm256_broadcast_sd(w + r);
        acc[r][0] = _mm256_fmadd_pd(wr, x0, acc[r][0]);
        acc[r][1] = _mm256_fmadd_pd(wr, x1, acc[r][1]);
      }
    }
    for (int r = 0; r < kRowBlock; ++r) {
      const int i = i0 + r;
      if (i < v.dim) {
        distance0 = _mm256_fmadd_pd(acc[r][0], acc[r][0], distance0);
        distance1 = _mm256_fmadd_pd(acc[r][1], acc[r][1], distance1);
      } else if (i < num_rows) {
        alignas(32) double out[8];
        _mm256_store_pd(out, acc[r][0]);
        _mm256_store_pd(out + 4, acc[r][1]);
        for (int f = 0; f < 8; ++f) v.extra[(t0 + f) * v.extra_stride + (i - v.dim)] = out[f];
      }
    }
    if (limits != nullptr && i0 < v.dim) {
      const __m256d beyond = _mm256_and_pd(_mm256_cmp_pd(distance0, _mm256_loadu_pd(limits), _CMP_GT_OQ),
                                           _mm256_cmp_pd(distance1, _mm256_loadu_pd(limits + 4), _CMP_GT_OQ));
      if (_mm256_movemask_pd(beyond) == 0xF) return false;
    }
  }
  _mm256_storeu_pd(v.distances + t0, distance0);
  _mm256_storeu_pd(v.distances + t0 + 4, distance1);
  return true;
}

// One frame: the four rows of a block in one register, the same FMAs as a tile's lanes.
__attribute__((target("avx2,fma"))) void project_frame_avx2(const Views& v, Eigen::Index t) {
  double distance = 0;
  const int num_rows = v.dim + v.extra_rows;
  for (int i0 = 0; i0 < num_rows; i0 += kRowBlock) {
    const int last = std::min(i0 + kRowBlock - 1, v.dim - 1);
    __m256d acc = _mm256_setzero_pd();
    for (int j = 0; j <= last; ++j) {
      const __m256d x = _mm256_set1_pd(v.frames[j * v.frames_stride + t] - v.mean[j]);
      acc = _mm256_fmadd_pd(_mm256_loadu_pd(v.rows + j * v.padded_rows + i0), x, acc);
    }
    alignas(32) double out[kRowBlock];
    _mm256_store_pd(out, acc);
    for (int r = 0; r < kRowBlock; ++r) {
      const int i = i0 + r;
      if (i < v.dim) {
        distance = _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(out[r]), _mm_set_sd(out[r]), _mm_set_sd(distance)));
      } else if (i < num_rows) {
        v.extra[t * v.extra_stride + (i - v.dim)] = out[r];
      }
    }
  }
  v.distances[t] = distance;
}

// The centred tile in `buffer`, 32-byte aligned for the aligned loads.
double* aligned_tile(int dim, std::vector<double>* buffer) {
  buffer->resize(static_cast<size_t>(dim) * 8 + 4);
  double* centred = buffer->data();
  while (reinterpret_cast<std::uintptr_t>(centred) % 32 != 0) ++centred;
  return centred;
}

void project_avx2(const Views& v, Eigen::Index num_frames) {
  Eigen::Index t = 0;
  if (num_frames >= 8) {  // streaming's one-frame calls need no tile
    std::vector<double> buffer;
    double* centred = aligned_tile(v.dim, &buffer);
    for (; t + 8 <= num_frames; t += 8) project_tile_avx2(v, t, centred, nullptr);
  }
  for (; t < num_frames; ++t) project_frame_avx2(v, t);
}

#endif  // AVHMM_AVX2_KERNEL

}  // namespace

GaussianProjection make_gaussian_projection(const Eigen::MatrixXd& cholesky, const Eigen::VectorXd& mean,
                                            const Eigen::MatrixXd& extra) {
  const int dim = static_cast<int>(cholesky.rows());
  const int extra_rows = static_cast<int>(extra.rows());
  assert(cholesky.cols() == dim && mean.size() == dim && (extra_rows == 0 || extra.cols() == dim));
  GaussianProjection p;
  p.dim = dim;
  p.extra_rows = extra_rows;
  p.mean = mean;
  const int padded = (dim + extra_rows + kRowBlock - 1) / kRowBlock * kRowBlock;
  p.rows = Eigen::MatrixXd::Zero(padded, dim);
  p.rows.topRows(dim) = cholesky.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(dim, dim));
  p.rows.topRows(dim).triangularView<Eigen::StrictlyUpper>().setZero();
  if (extra_rows > 0) p.rows.middleRows(dim, extra_rows) = extra;
  return p;
}

bool projection_kernel_supported(ProjectionKernel kernel) {
  switch (kernel) {
    case ProjectionKernel::kPortable:
      return true;
    case ProjectionKernel::kAvx2Fma:
#if AVHMM_AVX2_KERNEL
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
  }
  return false;
}

ProjectionKernel fastest_projection_kernel() {
  return projection_kernel_supported(ProjectionKernel::kAvx2Fma) ? ProjectionKernel::kAvx2Fma
                                                                  : ProjectionKernel::kPortable;
}

std::vector<ProjectionKernel> supported_projection_kernels() {
  std::vector<ProjectionKernel> out{ProjectionKernel::kPortable};
  if (projection_kernel_supported(ProjectionKernel::kAvx2Fma)) out.push_back(ProjectionKernel::kAvx2Fma);
  return out;
}

const char* projection_kernel_name(ProjectionKernel kernel) {
  return kernel == ProjectionKernel::kAvx2Fma ? "avx2" : "portable";
}

void project_frames(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                    Eigen::Ref<Eigen::VectorXd> squared_distances, Eigen::Ref<Eigen::MatrixXd> extra,
                    ProjectionKernel kernel) {
  assert(frames.cols() == projection.dim && squared_distances.size() == frames.rows());
  assert(extra.rows() == projection.extra_rows && (extra.rows() == 0 || extra.cols() == frames.rows()));
  assert(projection_kernel_supported(kernel));
  const Views views{projection.rows.data(), projection.rows.rows(), projection.dim, projection.extra_rows,
                    projection.mean.data(), frames.data(), frames.outerStride(), squared_distances.data(),
                    extra.data(), extra.outerStride()};
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx2Fma) {
    project_avx2(views, frames.rows());
    return;
  }
#endif
  (void)kernel;
  project_portable(views, frames.rows());
}

}  // namespace avhmm

namespace avhmm {

int projection_tile_frames(ProjectionKernel kernel) {
  return kernel == ProjectionKernel::kAvx2Fma ? 8 : kPortableTile;
}

bool project_tile_bounded(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                          Eigen::Index t0, int count, const double* limits, double* distances,
                          ProjectionKernel kernel, std::vector<double>* scratch) {
  assert(projection.extra_rows == 0 && frames.cols() == projection.dim);
  assert(count >= 1 && count <= projection_tile_frames(kernel) && t0 + count <= frames.rows());
  assert(projection_kernel_supported(kernel));
  // The views start at frame t0, so that distances[f] is frame t0 + f's.
  const Views v{projection.rows.data(), projection.rows.rows(), projection.dim, 0, projection.mean.data(),
                frames.data() + t0, frames.outerStride(), distances, nullptr, 0};
  const bool whole = count == projection_tile_frames(kernel);
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx2Fma) {
    if (whole) return project_tile_avx2(v, 0, aligned_tile(v.dim, scratch), limits);
    for (int t = 0; t < count; ++t) project_frame_avx2(v, t);
    return true;
  }
#endif
  (void)kernel;
  scratch->resize(static_cast<size_t>(v.dim) * kPortableTile);
  if (whole) return project_frames_portable<kPortableTile>(v, 0, scratch->data(), limits);
  for (int t = 0; t < count; ++t) project_frames_portable<1>(v, t, scratch->data(), nullptr);
  return true;
}

}  // namespace avhmm
