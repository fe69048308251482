// The full-covariance statistics kernel against Eigen's W Wᵀ, for each kernel this CPU has,
// at dimensions that leave every remainder of its 8 × 4 (AVX-512: 8 × 8) blocks, and split over calls (the
// sums run over the frames in order whatever the split).
#include "avhmm/hmm/outer_product_kernel.h"

#include <gtest/gtest.h>

#include <string>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

TEST(OuterProductKernel, LowerTriangleEqualsWWTransposedAndSplitsDoNotMatter) {
  Random rng(5);
  for (int D : {1, 3, 4, 5, 8, 13, 123}) {
    for (int n : {1, 7, 130}) {
      const int P = outer_product_padded_rows(D);
      Eigen::MatrixXd W = Eigen::MatrixXd::Zero(P, n);
      for (int t = 0; t < n; ++t)
        for (int i = 0; i < D; ++i) W(i, t) = rng.normal();
      const Eigen::MatrixXd expected = W.topRows(D) * W.topRows(D).transpose();
      Eigen::MatrixXd avx2;
      for (ProjectionKernel kernel : supported_projection_kernels()) {
        SCOPED_TRACE(std::string(projection_kernel_name(kernel)) + " D=" + std::to_string(D) + " n=" + std::to_string(n));
        Eigen::MatrixXd whole = Eigen::MatrixXd::Zero(P, P), split = Eigen::MatrixXd::Zero(P, P);
        add_outer_products(W, whole, D, kernel);
        const int half = n / 2;
        if (half > 0) add_outer_products(W.leftCols(half), split, D, kernel);
        add_outer_products(W.rightCols(n - half), split, D, kernel);
        for (int j = 0; j < D; ++j)
          for (int i = j; i < D; ++i) {
            EXPECT_NEAR(whole(i, j), expected(i, j), 1e-13 * n) << i << "," << j;
            EXPECT_EQ(split(i, j), whole(i, j)) << i << "," << j;
          }
        EXPECT_TRUE(whole.bottomRows(P - D).isZero(0.0));
        // AVX-512 is AVX2's arithmetic in wider registers: the same lower triangle, bit for bit.
        if (kernel == ProjectionKernel::kAvx2Fma) avx2 = whole;
        if (kernel == ProjectionKernel::kAvx512) {
          for (int j = 0; j < D; ++j)
            for (int i = j; i < D; ++i) EXPECT_EQ(whole(i, j), avx2(i, j)) << "avx512 vs avx2 " << i << "," << j;
        }
      }
    }
  }
}

}  // namespace
}  // namespace avhmm
