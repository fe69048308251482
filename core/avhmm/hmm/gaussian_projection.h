// Squared Mahalanobis distances ‖L⁻¹(o_t − μ)‖² of frames to one Gaussian (Σ = L Lᵀ), with
// optionally a linear map A (o_t − μ) of the same centred frames, read off one triangular
// product [L⁻¹; A] (o_t − μ). This is the hot loop of full-covariance densities: Baum-Welch's
// E-step (gaussian.h, no A) and inversion's audio terms (conditional_model.h, A = the
// regression B), nearly all of either's time at D ≈ 121.
//
// Two kernels compute it, chosen at run time: plain loops that the compiler vectorises for
// any target (SSE2, wasm SIMD), and AVX2+FMA intrinsics on x86-64 CPUs that have them. Every
// output is the same sequence of operations in both, over j = 0, 1, …, so they differ only by
// FMA's single rounding (~1e-16 relative), and the portable kernel gives the same bits on
// every target; within one kernel a frame's results do not depend on how many frames are
// computed with it (streaming's one frame equals batch's).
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
};

bool projection_kernel_supported(ProjectionKernel kernel);
// kAvx2Fma when this CPU supports it, else kPortable.
ProjectionKernel fastest_projection_kernel();
// Every kernel this CPU supports, kPortable first.
std::vector<ProjectionKernel> supported_projection_kernels();
// "portable" or "avx2" (the CLI's --kernel spelling).
const char* projection_kernel_name(ProjectionKernel kernel);

// frames: [T, D] as rows (finite; the caller checks). Writes the squared distances [T] and
// A (o_t − μ) [rows of A, T]. `kernel` must be supported.
void project_frames(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                    Eigen::Ref<Eigen::VectorXd> squared_distances, Eigen::Ref<Eigen::MatrixXd> extra,
                    ProjectionKernel kernel);

// Frames per tile of project_tile_bounded: 8 (kAvx2Fma) or 4 (kPortable).
int projection_tile_frames(ProjectionKernel kernel);

// For pruning (gaussian.h, pruned_component_log_densities): the squared distances of frames
// t0 … t0+count-1 of `frames` [T, D] into distances[0 … count-1], count ≤
// projection_tile_frames(kernel), the same bits as project_frames gives them, unless it
// gives up: after each block of 4 rows of L⁻¹ it compares every frame's partial sum
// Σ_{i<r} z_i² (z = L⁻¹(o − μ)) with limits[f]; when all exceed their limit it returns false
// and writes nothing. The partial sums only grow (each term is ≥ 0 and rounding to nearest
// keeps a + b ≥ a), so false means every frame's distance > its limit. A NaN or +Inf limit
// never gives up; a short tile (count < projection_tile_frames) is computed in full.
// No A rows (extra_rows = 0). scratch: the caller's buffer, reused between calls.
bool project_tile_bounded(const GaussianProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& frames,
                          Eigen::Index t0, int count, const double* limits, double* distances,
                          ProjectionKernel kernel, std::vector<double>* scratch);

}  // namespace avhmm
