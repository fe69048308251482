// Squared Mahalanobis distances ‖L⁻¹(o_t − μ)‖² of frames to one Gaussian (Σ = L Lᵀ), with
// optionally a linear map A (o_t − μ) of the same centred frames, read off one triangular
// product [L⁻¹; A] (o_t − μ). This is the hot loop of full-covariance densities: Baum-Welch's
// E-step (gaussian.h, no A) and inversion's audio terms (conditional_model.h, A = the
// regression B), nearly all of either's time at D ≈ 121.
//
// Kernels, chosen at run time: plain loops that the compiler vectorises for any target
// (SSE2, wasm SIMD), AVX2+FMA intrinsics on x86-64 CPUs that have them, and AVX-512 (the
// E-step's tiles in 8-lane registers, the AVX2 operations lane for lane, so the same bits).
// Every output is the same sequence of operations in all, over j = 0, 1, …, so they differ
// only by FMA's single rounding (~1e-16 relative), and the portable kernel gives the same
// bits on every target; within one kernel a frame's results do not depend on how many frames
// are computed with it (streaming's one frame equals batch's).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace avhmm {

struct GaussianProjection {
  int dim = 0;          // D
  int extra_rows = 0;   // rows of A (0: distances only)
  // [L⁻¹; A], column-major, rows zero-padded to a multiple of 4 [round_up(D + rows of A, 4), D].
  // Zero above the diagonal: column j is nonzero from row j down.
  Eigen::MatrixXd rows;
  Eigen::VectorXd mean;  // μ [D]
};

// cholesky: lower factor L of Σ [D, D]; mean: μ [D]; extra: A [rows, D] (none: distances only).
GaussianProjection make_gaussian_projection(const Eigen::MatrixXd& cholesky, const Eigen::VectorXd& mean,
                                            const Eigen::MatrixXd& extra = Eigen::MatrixXd());

enum class ProjectionKernel {
  kPortable,  // plain loops (every target)
  kAvx2Fma,   // x86-64 with AVX2 and FMA
  kAvx512,    // x86-64 with AVX-512F: kAvx2Fma's operations in 8-lane registers, the same bits
};

bool projection_kernel_supported(ProjectionKernel kernel);
// The fastest kernel this CPU supports: kAvx512, else kAvx2Fma, else kPortable.
ProjectionKernel fastest_projection_kernel();
// Every kernel this CPU supports, kPortable first.
std::vector<ProjectionKernel> supported_projection_kernels();
// "portable", "avx2" or "avx512" (the CLI's --kernel spelling).
const char* projection_kernel_name(ProjectionKernel kernel);

// frames: [T, D] as rows (finite; the caller checks). Writes the squared distances [T] and
// A (o_t − μ) [rows of A, T]. `kernel` must be supported.
void project_frames(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                    Eigen::Ref<Eigen::VectorXd> squared_distances, Eigen::Ref<Eigen::MatrixXd> extra,
                    ProjectionKernel kernel);

// For the E-step's pruning (gaussian.h, pruned_component_log_densities): up to 8 frames of a
// sequence, gathered in any order, whose squared distances to one Gaussian are summed a range
// of rows of L⁻¹ at a time, so that a frame is dropped as soon as its partial sum
// Σ_{i<r} z_i² (z = L⁻¹(o − μ)) bounds it out (each term is ≥ 0 and rounding to nearest
// keeps a + b ≥ a, so the sums only grow), and the frames still in are regrouped with others
// before the next range.
inline constexpr int kProjectionTileFrames = 8;
// Range ends are multiples of this, or D.
inline constexpr int kProjectionRowStep = 8;

struct ProjectionTile {
  int count = 0;                                   // frames in use, 1 … kProjectionTileFrames
  Eigen::Index frames[kProjectionTileFrames] = {};  // their rows in the frame matrix
  double partial[kProjectionTileFrames] = {};       // Σ_{i<rows_done} z_i² (0 before the first range)
  int rows_done = 0;
};

// Adds rows [tile->rows_done, row_end) of ‖L⁻¹(o − μ)‖² to tile->partial[0 … count-1] and sets
// rows_done = row_end (row_end > rows_done: a multiple of kProjectionRowStep, or D). Once
// rows_done = D, partial[f] has the bits project_frames gives frame frames[f] with the same
// kernel: every kernel adds the rows in order, and a sum carried between calls through memory
// is unchanged. columns: the frames as columns [D, T] (each frame contiguous, so a tile gathers
// eight runs of memory). No A rows (extra_rows = 0). scratch: the caller's buffer, reused.
void project_tile_rows(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& columns,
                       int row_end, ProjectionKernel kernel, ProjectionTile* tile, std::vector<double>* scratch);

}  // namespace avhmm
