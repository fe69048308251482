// The diagonal-covariance kernels against the definition computed another way (Σ_d of
// (o − μ)²/σ² per frame, a dense γᵀ [x, x²]), for each kernel this CPU has, at sizes that
// leave every remainder of the 4-component blocks and 8- or 4-frame tiles; and the kernels
// against each other (only FMA's rounding apart).
#include "avhmm/hmm/diagonal_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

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

// The sparse pairs against a dense loop over [x, x²]; blocks of components and frames split
// across calls (consecutive sequences) give the same bits as one call.
TEST(DiagonalKernels, AccumulationSumsThePairsOfEveryFrame) {
  Random rng(4);
  const int T = 37, D = 7, K = 5;
  const Eigen::MatrixXd X = random_matrix(rng, D, T, 1.0);
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(T, K);
  SparsePosteriors all, head, tail;
  all.clear(), head.clear(), tail.clear();
  const int split = 20;
  for (int t = 0; t < T; ++t) {
    SparsePosteriors& part = t < split ? head : tail;
    for (int k = 0; k < K; ++k) {
      if ((t + k) % 3 == 0) continue;
      gamma(t, k) = rng.uniform();
      for (SparsePosteriors* p : {&all, &part}) {
        p->component.push_back(k);
        p->gamma.push_back(gamma(t, k));
      }
    }
    all.row_start.push_back(static_cast<Eigen::Index>(all.gamma.size()));
    part.row_start.push_back(static_cast<Eigen::Index>(part.gamma.size()));
  }
  Eigen::MatrixXd moments(2 * D, T);
  moments << X, X.cwiseAbs2();
  const Eigen::MatrixXd expected = moments * gamma;
  for (ProjectionKernel kernel : supported_projection_kernels()) {
    SCOPED_TRACE(projection_kernel_name(kernel));
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(2 * D, K), blocks = sums;
    Eigen::VectorXd occupancy = Eigen::VectorXd::Zero(K), block_occupancy = occupancy;
    std::vector<long> frames(K, 0), block_frames(K, 0);
    accumulate_posterior_moments(all, X, 0, K, sums, occupancy.data(), frames.data(), kernel);
    for (int k_begin : {0, 2}) {
      const int k_end = k_begin == 0 ? 2 : K;
      accumulate_posterior_moments(head, X.leftCols(split), k_begin, k_end, blocks, block_occupancy.data(),
                                   block_frames.data(), kernel);
      accumulate_posterior_moments(tail, X.rightCols(T - split), k_begin, k_end, blocks, block_occupancy.data(),
                                   block_frames.data(), kernel);
    }
    EXPECT_LT((sums - expected).cwiseAbs().maxCoeff(), 1e-14 * (1 + expected.cwiseAbs().maxCoeff()));
    EXPECT_LT((occupancy - gamma.colwise().sum().transpose()).cwiseAbs().maxCoeff(), 1e-14);
    for (int k = 0; k < K; ++k) {
      long count = 0;
      for (int t = 0; t < T; ++t) count += gamma(t, k) != 0;
      EXPECT_EQ(frames[k], count);
    }
    EXPECT_EQ(blocks, sums);
    EXPECT_EQ(block_occupancy, occupancy);
    EXPECT_EQ(block_frames, frames);
  }
}

}  // namespace
}  // namespace avhmm
