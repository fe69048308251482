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
template <int F>
void project_frames_portable(const Views& v, Eigen::Index t0, double* centred) {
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
  }
  for (int f = 0; f < F; ++f) v.distances[t0 + f] = distance[f];
}

void project_portable(const Views& v, Eigen::Index num_frames) {
  constexpr int kTile = kPortableTile;
  std::vector<double> centred(static_cast<size_t>(v.dim) * (num_frames >= kTile ? kTile : 1));
  Eigen::Index t = 0;
  for (; t + kTile <= num_frames; t += kTile) project_frames_portable<kTile>(v, t, centred.data());
  for (; t < num_frames; ++t) project_frames_portable<1>(v, t, centred.data());
}

// Rows [r0, r1) of a gathered tile's distances (project_tile_rows), the operations of
// project_frames_portable for those rows: centred [r1, 8] j-major, partial [8] in and out.
// Blocks of two rows keep the 16 accumulators in the 16 registers of SSE2 / wasm SIMD (a row
// adds w_ij x_j up to its block's last row; the zeros above the diagonal add exact zeros,
// so the bits do not depend on the block).
void tile_rows_portable(const double* rows, Eigen::Index padded_rows, int dim, const double* centred, int r0,
                        int r1, double* partial) {
  constexpr int F = kProjectionTileFrames, kPair = 2;
  for (int i0 = r0; i0 < r1; i0 += kPair) {
    const int last = std::min(i0 + kPair - 1, dim - 1);
    double acc[kPair][F] = {};
    for (int j = 0; j <= last; ++j) {
      const double* w = rows + j * padded_rows + i0;
      const double* x = centred + j * F;
      for (int r = 0; r < kPair; ++r) {
        for (int f = 0; f < F; ++f) acc[r][f] += w[r] * x[f];
      }
    }
    for (int r = 0; r < kPair && i0 + r < dim; ++r)
      for (int f = 0; f < F; ++f) partial[f] += acc[r][f] * acc[r][f];
  }
}

// The centred tile of 8 frames in `buffer`, 64-byte aligned for the aligned loads.
double* aligned_tile(int dim, std::vector<double>* buffer) {
  buffer->resize(static_cast<size_t>(dim) * 8 + 8);
  double* centred = buffer->data();
  while (reinterpret_cast<std::uintptr_t>(centred) % 64 != 0) ++centred;
  return centred;
}

// centred[j * 8 + f] = frame[f][j] − mean[j] for j < rows: a gathered tile in the kernels'
// j-major layout.
void gather_tile(const double* const* frame, const double* mean, int rows, double* centred) {
  for (int j = 0; j < rows; ++j)
    for (int f = 0; f < kProjectionTileFrames; ++f) centred[j * kProjectionTileFrames + f] = frame[f][j] - mean[j];
}

#if AVHMM_AVX2_KERNEL

// Eight frames (two registers) against four rows: eight independent FMA chains, as many
// as the FMA units' latency × throughput needs.
__attribute__((target("avx2,fma"))) void project_tile_avx2(const Views& v, Eigen::Index t0, double* centred) {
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
  }
  _mm256_storeu_pd(v.distances + t0, distance0);
  _mm256_storeu_pd(v.distances + t0 + 4, distance1);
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

// Rows [r0, r1) of a gathered tile (project_tile_rows): project_tile_avx2's operations for
// those rows, the sums carried in and out through partial [8].
__attribute__((target("avx2,fma"))) void tile_rows_avx2(const double* rows, Eigen::Index padded_rows, int dim,
                                                        const double* centred, int r0, int r1, double* partial) {
  __m256d distance0 = _mm256_loadu_pd(partial), distance1 = _mm256_loadu_pd(partial + 4);
  for (int i0 = r0; i0 < r1; i0 += kRowBlock) {
    const int last = std::min(i0 + kRowBlock - 1, dim - 1);
    __m256d acc[kRowBlock][2];
    for (int r = 0; r < kRowBlock; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_pd();
    for (int j = 0; j <= last; ++j) {
      const double* w = rows + j * padded_rows + i0;
      const __m256d x0 = _mm256_load_pd(centred + j * 8), x1 = _mm256_load_pd(centred + j * 8 + 4);
      for (int r = 0; r < kRowBlock; ++r) {
        const __m256d wr = _mm256_broadcast_sd(w + r);
        acc[r][0] = _mm256_fmadd_pd(wr, x0, acc[r][0]);
        acc[r][1] = _mm256_fmadd_pd(wr, x1, acc[r][1]);
      }
    }
    for (int r = 0; r < kRowBlock && i0 + r < dim; ++r) {
      distance0 = _mm256_fmadd_pd(acc[r][0], acc[r][0], distance0);
      distance1 = _mm256_fmadd_pd(acc[r][1], acc[r][1], distance1);
    }
  }
  _mm256_storeu_pd(partial, distance0);
  _mm256_storeu_pd(partial + 4, distance1);
}

// The same with the eight frames in one 8-lane register and blocks of eight rows: eight
// independent FMA chains, each lane doing what tile_rows_avx2 does for it. A row of a block
// adds w_ij x_j for j up to the block's last row, where w_ij = 0 above the diagonal adds an
// exact zero, so the sums keep tile_rows_avx2's bits. Blocks that would read past the padded
// rows fall back to four rows.
__attribute__((target("avx512f,avx2,fma"))) void tile_rows_avx512(const double* rows, Eigen::Index padded_rows,
                                                                  int dim, const double* centred, int r0, int r1,
                                                                  double* partial) {
  constexpr int kWideBlock = 8;
  __m512d distance = _mm512_loadu_pd(partial);
  int i0 = r0;
  for (; i0 < r1 && i0 + kWideBlock <= padded_rows; i0 += kWideBlock) {
    const int last = std::min(i0 + kWideBlock - 1, dim - 1);
    __m512d acc[kWideBlock];
    for (int r = 0; r < kWideBlock; ++r) acc[r] = _mm512_setzero_pd();
    for (int j = 0; j <= last; ++j) {
      const double* w = rows + j * padded_rows + i0;
      const __m512d x = _mm512_load_pd(centred + j * 8);
      for (int r = 0; r < kWideBlock; ++r) acc[r] = _mm512_fmadd_pd(_mm512_set1_pd(w[r]), x, acc[r]);
    }
    for (int r = 0; r < kWideBlock && i0 + r < dim; ++r) distance = _mm512_fmadd_pd(acc[r], acc[r], distance);
  }
  for (; i0 < r1; i0 += kRowBlock) {
    const int last = std::min(i0 + kRowBlock - 1, dim - 1);
    __m512d acc[kRowBlock];
    for (int r = 0; r < kRowBlock; ++r) acc[r] = _mm512_setzero_pd();
    for (int j = 0; j <= last; ++j) {
      const double* w = rows + j * padded_rows + i0;
      const __m512d x = _mm512_load_pd(centred + j * 8);
      for (int r = 0; r < kRowBlock; ++r) acc[r] = _mm512_fmadd_pd(_mm512_set1_pd(w[r]), x, acc[r]);
    }
    for (int r = 0; r < kRowBlock && i0 + r < dim; ++r) distance = _mm512_fmadd_pd(acc[r], acc[r], distance);
  }
  _mm512_storeu_pd(partial, distance);
}


void project_avx2(const Views& v, Eigen::Index num_frames) {
  Eigen::Index t = 0;
  if (num_frames >= 8) {  // streaming's one-frame calls need no tile
    std::vector<double> buffer;
    double* centred = aligned_tile(v.dim, &buffer);
    for (; t + 8 <= num_frames; t += 8) project_tile_avx2(v, t, centred);
  }
  for (; t < num_frames; ++t) project_frame_avx2(v, t);
}

// gather_tile with 8 × 8 blocks transposed in registers (the same subtractions, so the same
// bits): row f of a block is frame f's x_j0 … x_j0+7, column j the tile's lanes for x_j0+j.
__attribute__((target("avx512f,avx2,fma"))) void gather_tile_avx512(const double* const* frame, const double* mean,
                                                                    int rows, double* centred) {
  const __m512i low = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);   // 128-bit lanes a0 b0 a2 b2
  const __m512i high = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);  //                 a1 b1 a3 b3
  int j0 = 0;
  for (; j0 + 8 <= rows; j0 += 8) {
    __m512d r[8], t[8], u[8];
    for (int f = 0; f < 8; ++f) r[f] = _mm512_loadu_pd(frame[f] + j0);
    for (int f = 0; f < 8; f += 2) {
      t[f] = _mm512_unpacklo_pd(r[f], r[f + 1]);      // f,f+1 at j = 0 2 4 6
      t[f + 1] = _mm512_unpackhi_pd(r[f], r[f + 1]);  // f,f+1 at j = 1 3 5 7
    }
    for (int q = 0; q < 8; q += 4) {  // frames q … q+3
      u[q + 0] = _mm512_permutex2var_pd(t[q + 0], low, t[q + 2]);   // j = 0 | 4
      u[q + 1] = _mm512_permutex2var_pd(t[q + 1], low, t[q + 3]);   // j = 1 | 5
      u[q + 2] = _mm512_permutex2var_pd(t[q + 0], high, t[q + 2]);  // j = 2 | 6
      u[q + 3] = _mm512_permutex2var_pd(t[q + 1], high, t[q + 3]);  // j = 3 | 7
    }
    for (int j = 0; j < 4; ++j) {
      const __m512d lo = _mm512_shuffle_f64x2(u[j], u[4 + j], 0x44);  // x_j0+j of frames 0 … 7
      const __m512d hi = _mm512_shuffle_f64x2(u[j], u[4 + j], 0xEE);  // x_j0+j+4
      _mm512_store_pd(centred + (j0 + j) * 8, _mm512_sub_pd(lo, _mm512_set1_pd(mean[j0 + j])));
      _mm512_store_pd(centred + (j0 + j + 4) * 8, _mm512_sub_pd(hi, _mm512_set1_pd(mean[j0 + j + 4])));
    }
  }
  for (int j = j0; j < rows; ++j)
    for (int f = 0; f < 8; ++f) centred[j * 8 + f] = frame[f][j] - mean[j];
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
    case ProjectionKernel::kAvx512:
#if AVHMM_AVX2_KERNEL
      __builtin_cpu_init();  // libgcc also checks that the OS saves the 512-bit state
      return __builtin_cpu_supports("avx512f") && projection_kernel_supported(ProjectionKernel::kAvx2Fma);
#else
      return false;
#endif
  }
  return false;
}

ProjectionKernel fastest_projection_kernel() {
  if (projection_kernel_supported(ProjectionKernel::kAvx512)) return ProjectionKernel::kAvx512;
  if (projection_kernel_supported(ProjectionKernel::kAvx2Fma)) return ProjectionKernel::kAvx2Fma;
  return ProjectionKernel::kPortable;
}

std::vector<ProjectionKernel> supported_projection_kernels() {
  std::vector<ProjectionKernel> out{ProjectionKernel::kPortable};
  for (ProjectionKernel k : {ProjectionKernel::kAvx2Fma, ProjectionKernel::kAvx512})
    if (projection_kernel_supported(k)) out.push_back(k);
  return out;
}

const char* projection_kernel_name(ProjectionKernel kernel) {
  switch (kernel) {
    case ProjectionKernel::kAvx2Fma:
      return "avx2";
    case ProjectionKernel::kAvx512:
      return "avx512";
    case ProjectionKernel::kPortable:
      break;
  }
  return "portable";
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
  // kAvx512 has the same bits as kAvx2Fma by definition; only the E-step's tiles have an
  // 8-lane body (project_tile_rows), the batch and streaming distances use the AVX2 one.
  if (kernel == ProjectionKernel::kAvx2Fma || kernel == ProjectionKernel::kAvx512) {
    project_avx2(views, frames.rows());
    return;
  }
#endif
  (void)kernel;
  project_portable(views, frames.rows());
}

}  // namespace avhmm

namespace avhmm {

void project_tile_rows(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& columns,
                       int row_end, ProjectionKernel kernel, ProjectionTile* tile, std::vector<double>* scratch) {
  const int dim = projection.dim, r0 = tile->rows_done;
  assert(projection.extra_rows == 0 && columns.rows() == dim);
  assert(tile->count >= 1 && tile->count <= kProjectionTileFrames);
  assert(row_end > r0 && row_end <= dim && (row_end == dim || row_end % kProjectionRowStep == 0));
  assert(r0 % kProjectionRowStep == 0);
  assert(projection_kernel_supported(kernel));
  // Rows below row_end use x_j for j < row_end only (zero above the diagonal). Unused lanes
  // repeat the first frame and are not written back.
  double* centred = aligned_tile(dim, scratch);
  const double* frame[kProjectionTileFrames];
  for (int f = 0; f < kProjectionTileFrames; ++f) {
    const Eigen::Index t = tile->frames[f < tile->count ? f : 0];
    assert(t >= 0 && t < columns.cols());
    frame[f] = columns.data() + t * columns.outerStride();
  }
  const double* mean = projection.mean.data();
  double partial[kProjectionTileFrames] = {};
  std::copy(tile->partial, tile->partial + tile->count, partial);
  const double* w = projection.rows.data();
  const Eigen::Index padded = projection.rows.rows();
#if AVHMM_AVX2_KERNEL
  if (kernel == ProjectionKernel::kAvx512) {
    gather_tile_avx512(frame, mean, row_end, centred);
    tile_rows_avx512(w, padded, dim, centred, r0, row_end, partial);
  } else {
    gather_tile(frame, mean, row_end, centred);
    if (kernel == ProjectionKernel::kAvx2Fma) tile_rows_avx2(w, padded, dim, centred, r0, row_end, partial);
    else tile_rows_portable(w, padded, dim, centred, r0, row_end, partial);
  }
#else
  (void)kernel;
  gather_tile(frame, mean, row_end, centred);
  tile_rows_portable(w, padded, dim, centred, r0, row_end, partial);
#endif
  std::copy(partial, partial + tile->count, tile->partial);
  tile->rows_done = row_end;
}

}  // namespace avhmm
