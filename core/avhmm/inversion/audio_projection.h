// The hot loop of inversion with full covariances (conditional_model.h): for one Gaussian
// and every audio frame o_at, the squared Mahalanobis distance ‖L⁻¹(o_at − μ^a)‖² (L the
// Cholesky factor of Σ^a) and the regression B (o_at − μ^a), both read off one triangular
// product [L⁻¹; B] (o_at − μ^a). At Da = 121 this is nearly all of an utterance's audio terms.
//
// Two kernels compute it, chosen at run time: plain loops that the compiler vectorises for
// any target (SSE2, wasm SIMD), and AVX2+FMA intrinsics on x86-64 CPUs that have them. Every
// output is the same sequence of operations in both, over j = 0, 1, …, so they differ only by
// FMA's single rounding (~1e-16 relative); and within one kernel a frame's results do not
// depend on how many frames are computed with it (streaming's one frame equals batch's).
#pragma once

#include <Eigen/Core>

namespace avhmm {

struct AudioProjection {
  int audio_dim = 0;   // Da
  int visual_dim = 0;  // K
  // [L⁻¹; B], column-major, rows zero-padded to a multiple of 4 [round_up(Da + K, 4), Da].
  // Zero above the diagonal: column j is nonzero from row j down.
  Eigen::MatrixXd rows;
  Eigen::VectorXd mean;  // μ^a [Da]
};

// cholesky: lower factor L of Σ^a [Da, Da]; regression: B [K, Da]; mean: μ^a [Da].
AudioProjection make_audio_projection(const Eigen::MatrixXd& cholesky, const Eigen::MatrixXd& regression,
                                      const Eigen::VectorXd& mean);

enum class ProjectionKernel {
  kPortable,  // plain loops (every target)
  kAvx2Fma,   // x86-64 with AVX2 and FMA
};

bool projection_kernel_supported(ProjectionKernel kernel);
// kAvx2Fma when this CPU supports it, else kPortable.
ProjectionKernel fastest_projection_kernel();

// audio: [T, Da] frames as rows (finite; the caller checks). Writes the squared distances
// [T] and the regression [K, T]. `kernel` must be supported.
void project_audio(const AudioProjection& projection, const Eigen::Ref<const Eigen::MatrixXd>& audio,
                   Eigen::Ref<Eigen::VectorXd> squared_distances, Eigen::Ref<Eigen::MatrixXd> regressed,
                   ProjectionKernel kernel);

}  // namespace avhmm
