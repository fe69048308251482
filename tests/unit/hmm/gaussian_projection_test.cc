// The full-covariance distance kernel against the definition computed another way (Eigen's
// triangular solve for ‖L⁻¹(o − μ)‖², a plain product for A (o − μ)), for each kernel this
// CPU has, at dimensions that leave every remainder of its row blocks and frame tiles.
#include "avhmm/hmm/gaussian_projection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

struct Case {
  int dim;
  int extra_rows;
};

Eigen::MatrixXd random_matrix(Random& rng, int rows, int cols) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

struct Gaussian {
  Eigen::MatrixXd cholesky;
  Eigen::MatrixXd extra;
  Eigen::VectorXd mean;
};

// Σ = Q Qᵀ/d + I/2: condition number in the tens, as normalised MFCC covariances are.
Gaussian random_gaussian(Random& rng, const Case& c) {
  const Eigen::MatrixXd q = random_matrix(rng, c.dim, c.dim);
  const Eigen::MatrixXd sigma =
      q * q.transpose() / c.dim + 0.5 * Eigen::MatrixXd::Identity(c.dim, c.dim);
  return {Eigen::LLT<Eigen::MatrixXd>(sigma).matrixL(), random_matrix(rng, c.extra_rows, c.dim),
          random_matrix(rng, c.dim, 1)};
}

class GaussianProjectionTest : public ::testing::TestWithParam<Case> {};

TEST_P(GaussianProjectionTest, EqualsTriangularSolveAndRegression) {
  const Case c = GetParam();
  Random rng(c.dim * 100 + c.extra_rows);
  const Gaussian g = random_gaussian(rng, c);
  const GaussianProjection projection = make_gaussian_projection(g.cholesky, g.mean, g.extra);
  for (int num_frames : {1, 3, 4, 5, 8, 9, 17, 40}) {
    const Eigen::MatrixXd frames = random_matrix(rng, num_frames, c.dim) * 2.0;
    const Eigen::MatrixXd centred = (frames.transpose().colwise() - g.mean);
    const Eigen::MatrixXd whitened = g.cholesky.triangularView<Eigen::Lower>().solve(centred);
    const Eigen::VectorXd expected_distances = whitened.colwise().squaredNorm().transpose();
    const Eigen::MatrixXd expected_extra = g.extra * centred;
    for (ProjectionKernel kernel : supported_projection_kernels()) {
      Eigen::VectorXd distances(num_frames);
      Eigen::MatrixXd extra(c.extra_rows, num_frames);
      project_frames(projection, frames, distances, extra, kernel);
      SCOPED_TRACE(std::string("kernel ") + projection_kernel_name(kernel) + ", " + std::to_string(num_frames) + " frames");
      for (int t = 0; t < num_frames; ++t) {
        EXPECT_NEAR(distances[t], expected_distances[t], 1e-12 * expected_distances[t]) << "frame " << t;
        for (int k = 0; k < c.extra_rows; ++k) {
          EXPECT_NEAR(extra(k, t), expected_extra(k, t), 1e-12 * (1 + centred.col(t).norm())) << "frame " << t;
        }
      }
    }
  }
}

// Streaming computes one frame at a time, batch inversion a whole utterance: within one
// kernel a frame's results must not depend on that, nor on the frames' memory layout.
TEST_P(GaussianProjectionTest, AFrameAloneEqualsTheSameFrameInABatchBitForBit) {
  const Case c = GetParam();
  Random rng(7 + c.dim);
  const Gaussian g = random_gaussian(rng, c);
  const GaussianProjection projection = make_gaussian_projection(g.cholesky, g.mean, g.extra);
  const int num_frames = 21;  // two 8-frame tiles and a remainder
  const Eigen::MatrixXd padded = random_matrix(rng, num_frames + 5, c.dim + 2);
  const auto frames = padded.block(3, 1, num_frames, c.dim);  // outer stride ≠ T
  for (ProjectionKernel kernel : supported_projection_kernels()) {
    Eigen::VectorXd distances(num_frames);
    Eigen::MatrixXd extra(c.extra_rows, num_frames);
    project_frames(projection, frames, distances, extra, kernel);
    for (int t = 0; t < num_frames; ++t) {
      Eigen::VectorXd one_distance(1);
      Eigen::MatrixXd one_extra(c.extra_rows, 1);
      const Eigen::MatrixXd frame = frames.row(t);
      project_frames(projection, frame, one_distance, one_extra, kernel);
      EXPECT_EQ(one_distance[0], distances[t]) << projection_kernel_name(kernel) << " frame " << t;
      EXPECT_EQ(one_extra.col(0), extra.col(t)) << projection_kernel_name(kernel) << " frame " << t;
    }
  }
}

// The E-step's tiles: frames gathered in any order and lane count, summed range by range of
// rows, end with the bits project_frames gives the same frames, and the partial sums never
// decrease from one range to the next (what makes them bounds).
TEST_P(GaussianProjectionTest, GatheredTileRunRangeByRangeEqualsProjectFramesBitForBit) {
  const Case c = GetParam();
  Random rng(11 + c.dim);
  const Gaussian g = random_gaussian(rng, c);
  const GaussianProjection projection = make_gaussian_projection(g.cholesky, g.mean);
  const int num_frames = 21;
  const Eigen::MatrixXd padded = random_matrix(rng, num_frames + 3, c.dim + 1) * 2.0;
  const auto frames = padded.block(2, 1, num_frames, c.dim);
  const Eigen::MatrixXd wide = padded.transpose();
  const auto columns = wide.block(1, 2, c.dim, num_frames);  // the tiles' layout [D, T], outer stride ≠ D
  std::vector<int> ends;  // every checkpoint a caller may use, then D
  for (int r = kProjectionRowStep; r < c.dim; r += kProjectionRowStep) ends.push_back(r);
  ends.push_back(c.dim);
  std::vector<double> scratch;
  for (ProjectionKernel kernel : supported_projection_kernels()) {
    SCOPED_TRACE(projection_kernel_name(kernel));
    Eigen::VectorXd expected(num_frames);
    Eigen::MatrixXd no_extra(0, num_frames);
    project_frames(projection, frames, expected, no_extra, kernel);
    for (int count = 1; count <= kProjectionTileFrames; ++count) {
      for (bool stepwise : {false, true}) {
        ProjectionTile tile;
        tile.count = count;
        for (int f = 0; f < count; ++f) tile.frames[f] = (num_frames - 1 - 3 * f + num_frames) % num_frames;
        if (stepwise) {
          std::vector<double> before(count, 0.0);
          for (int end : ends) {
            project_tile_rows(projection, columns, end, kernel, &tile, &scratch);
            ASSERT_EQ(tile.rows_done, end);
            for (int f = 0; f < count; ++f) {
              EXPECT_GE(tile.partial[f], before[f]) << "row " << end << " lane " << f;
              before[f] = tile.partial[f];
            }
          }
        } else {
          project_tile_rows(projection, columns, c.dim, kernel, &tile, &scratch);
        }
        for (int f = 0; f < count; ++f)
          EXPECT_EQ(tile.partial[f], expected[tile.frames[f]])
              << count << " lanes, " << (stepwise ? "range by range" : "in one go") << ", lane " << f;
      }
    }
  }
}

// kAvx512 is kAvx2Fma's arithmetic in wider registers: the same bits, tiles and batch alike.
TEST_P(GaussianProjectionTest, Avx512GivesTheBitsOfAvx2) {
  if (!projection_kernel_supported(ProjectionKernel::kAvx512))
    GTEST_SKIP() << "this CPU has no AVX-512F";
  const Case c = GetParam();
  Random rng(23 + c.dim);
  const Gaussian g = random_gaussian(rng, c);
  const GaussianProjection projection = make_gaussian_projection(g.cholesky, g.mean);
  const Eigen::MatrixXd frames = random_matrix(rng, c.dim, 19) * 3.0;  // [D, T]
  std::vector<double> scratch;
  for (int end = std::min(kProjectionRowStep, c.dim);; end = std::min(end + kProjectionRowStep, c.dim)) {
    ProjectionTile wide, narrow;
    wide.count = narrow.count = kProjectionTileFrames;
    for (int f = 0; f < kProjectionTileFrames; ++f) wide.frames[f] = narrow.frames[f] = (5 * f + 2) % 19;
    project_tile_rows(projection, frames, end, ProjectionKernel::kAvx512, &wide, &scratch);
    project_tile_rows(projection, frames, end, ProjectionKernel::kAvx2Fma, &narrow, &scratch);
    for (int f = 0; f < kProjectionTileFrames; ++f) EXPECT_EQ(wide.partial[f], narrow.partial[f]) << "rows " << end;
    if (end == c.dim) break;
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, GaussianProjectionTest,
                         ::testing::Values(Case{121, 2}, Case{121, 3}, Case{123, 0}, Case{13, 2}, Case{6, 2},
                                           Case{1, 1}, Case{1, 0}, Case{33, 7}));

// The dispatch must take the widest kernel the CPU has (else the speed the benchmark reports
// is not what users get), judged by the flags Linux lists in /proc/cpuinfo.
TEST(GaussianProjection, FastestKernelIsTheWidestTheCpuHas) {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  bool found = false, avx2 = false, fma = false, avx512 = false;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::string flag;
    while (words >> flag) {
      avx2 = avx2 || flag == "avx2";
      fma = fma || flag == "fma";
      avx512 = avx512 || flag == "avx512f";
    }
    found = true;
    break;
  }
  if (!found) GTEST_SKIP() << "no /proc/cpuinfo flags line to judge the dispatch by";
#if defined(__x86_64__)
  const ProjectionKernel widest = avx2 && fma && avx512 ? ProjectionKernel::kAvx512
                                 : avx2 && fma          ? ProjectionKernel::kAvx2Fma
                                                        : ProjectionKernel::kPortable;
  EXPECT_EQ(fastest_projection_kernel(), widest) << projection_kernel_name(fastest_projection_kernel());
#else
  EXPECT_EQ(fastest_projection_kernel(), ProjectionKernel::kPortable);
#endif
  EXPECT_TRUE(projection_kernel_supported(fastest_projection_kernel()));
}

}  // namespace
}  // namespace avhmm
