// The diagonal-covariance kernels against the definition computed another way (Σ_d of
// (o − μ)²/σ² per frame, a dense γᵀ [x, x²]), for each kernel this CPU has, at sizes that
// leave every remainder of the 4-component blocks and 8- or 4-frame tiles; and the kernels
// against each other (only FMA's rounding apart).
#include "avhmm/hmm/diagonal_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

Eigen::MatrixXd random_matrix(Random& rng, int rows, int cols, double scale) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

TEST(DiagonalKernels, DensitiesEqualTheDefinition) {
  Random rng(3);
  for (int K : {1, 4, 5, 57}) {
    for (int D : {1, 3, 123}) {
      const Eigen::MatrixXd means = random_matrix(rng, K, D, 1.0);
      Eigen::MatrixXd iv(K, D);
      for (Eigen::Index i = 0; i < iv.size(); ++i) iv.data()[i] = 0.5 + rng.uniform();
      const Eigen::VectorXd log_det = -iv.array().log().rowwise().sum();
      const DiagonalDensityWeights w = make_diagonal_density_weights(means, iv, log_det);
      for (int T : {1, 4, 7, 8, 13, 300}) {
        const Eigen::MatrixXd X = random_matrix(rng, T, D, 1.5);
        Eigen::MatrixXd expected(T, K);
        for (int t = 0; t < T; ++t)
          for (int k = 0; k < K; ++k)
            expected(t, k) = -0.5 * (((X.row(t) - means.row(k)).array().square() * iv.row(k).array()).sum() +
                                     log_det[k] + D * kLog2Pi);
        Eigen::MatrixXd portable, avx2;
        for (ProjectionKernel kernel : supported_projection_kernels()) {
          SCOPED_TRACE(std::string(projection_kernel_name(kernel)) + " K=" + std::to_string(K) +
                       " D=" + std::to_string(D) + " T=" + std::to_string(T));
          Eigen::MatrixXd got(T, K);
          diagonal_log_densities(w, X, got, kernel);
          // The expanded form cancels: its error is relative to Σ x²/σ² + Σ μ²/σ², not to the result.
          const double scale = 1 + X.cwiseAbs2().maxCoeff() * iv.maxCoeff() * D;
          EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-14 * scale);
          if (kernel == ProjectionKernel::kPortable) portable = got;
          else EXPECT_LT((got - portable).cwiseAbs().maxCoeff(), 1e-14 * scale);
          if (kernel == ProjectionKernel::kAvx2Fma) avx2 = got;
          if (kernel == ProjectionKernel::kAvx512) EXPECT_EQ(got, avx2) << "AVX-512 must give AVX2's bits";
        }
      }
    }
  }
}

TEST(DiagonalKernels, AccumulationSumsTheFramesAtOrAboveTheThreshold) {
  Random rng(4);
  const int T = 37, rows = 2 * 7;
  const Eigen::MatrixXd moments = random_matrix(rng, rows, T, 1.0);
  Eigen::VectorXd gamma(T);
  for (int t = 0; t < T; ++t) gamma[t] = t % 3 == 0 ? 0.0 : t % 3 == 1 ? 1e-12 : rng.uniform();
  gamma[5] = 1e-10;  // exactly at the threshold: kept
  for (ProjectionKernel kernel : supported_projection_kernels()) {
    SCOPED_TRACE(projection_kernel_name(kernel));
    Eigen::VectorXd sums = Eigen::VectorXd::Zero(rows), expected = Eigen::VectorXd::Zero(rows);
    double expected_occupancy = 0;
    long expected_frames = 0, frames = 0;
    for (int t = 0; t < T; ++t)
      if (gamma[t] >= 1e-10) {
        expected += gamma[t] * moments.col(t);
        expected_occupancy += gamma[t];
        ++expected_frames;
      }
    const double occupancy = accumulate_posterior_moments(gamma, moments, 1e-10, sums, &frames, kernel);
    EXPECT_EQ(occupancy, expected_occupancy);
    EXPECT_EQ(frames, expected_frames);
    EXPECT_LT((sums - expected).cwiseAbs().maxCoeff(), 1e-14 * (1 + expected.cwiseAbs().maxCoeff()));
  }
}

}  // namespace
}  // namespace avhmm
