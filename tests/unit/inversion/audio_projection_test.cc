// The full-covariance audio kernel against the definition computed another way (Eigen's
// triangular solve for ‖L⁻¹(o − μ)‖², a plain product for B (o − μ)), for each kernel this
// CPU has, at dimensions that leave every remainder of its row blocks and frame tiles.
#include "avhmm/inversion/audio_projection.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "avhmm/common/random.h"
#include "avhmm/inversion/conditional_model.h"
#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

struct Case {
  int audio_dim;
  int visual_dim;
};

Eigen::MatrixXd random_matrix(Random& rng, int rows, int cols) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

struct Gaussian {
  Eigen::MatrixXd cholesky;
  Eigen::MatrixXd regression;
  Eigen::VectorXd mean;
};

// Σ = Q Qᵀ/d + I/2: condition number in the tens, as normalised MFCC covariances are.
Gaussian random_gaussian(Random& rng, const Case& c) {
  const Eigen::MatrixXd q = random_matrix(rng, c.audio_dim, c.audio_dim);
  const Eigen::MatrixXd sigma =
      q * q.transpose() / c.audio_dim + 0.5 * Eigen::MatrixXd::Identity(c.audio_dim, c.audio_dim);
  return {Eigen::LLT<Eigen::MatrixXd>(sigma).matrixL(), random_matrix(rng, c.visual_dim, c.audio_dim),
          random_matrix(rng, c.audio_dim, 1)};
}

std::vector<ProjectionKernel> kernels_here() {
  std::vector<ProjectionKernel> out{ProjectionKernel::kPortable};
  if (projection_kernel_supported(ProjectionKernel::kAvx2Fma)) out.push_back(ProjectionKernel::kAvx2Fma);
  return out;
}

class AudioProjectionTest : public ::testing::TestWithParam<Case> {};

TEST_P(AudioProjectionTest, EqualsTriangularSolveAndRegression) {
  const Case c = GetParam();
  Random rng(c.audio_dim * 100 + c.visual_dim);
  const Gaussian g = random_gaussian(rng, c);
  const AudioProjection projection = make_audio_projection(g.cholesky, g.regression, g.mean);
  for (int frames : {1, 3, 4, 5, 8, 9, 17, 40}) {
    const Eigen::MatrixXd audio = random_matrix(rng, frames, c.audio_dim) * 2.0;
    const Eigen::MatrixXd centred = (audio.transpose().colwise() - g.mean);
    const Eigen::MatrixXd whitened = g.cholesky.triangularView<Eigen::Lower>().solve(centred);
    const Eigen::VectorXd expected_distances = whitened.colwise().squaredNorm().transpose();
    const Eigen::MatrixXd expected_regressed = g.regression * centred;
    for (ProjectionKernel kernel : kernels_here()) {
      Eigen::VectorXd distances(frames);
      Eigen::MatrixXd regressed(c.visual_dim, frames);
      project_audio(projection, audio, distances, regressed, kernel);
      SCOPED_TRACE("kernel " + std::to_string(static_cast<int>(kernel)) + ", " + std::to_string(frames) + " frames");
      for (int t = 0; t < frames; ++t) {
        EXPECT_NEAR(distances[t], expected_distances[t], 1e-12 * expected_distances[t]) << "frame " << t;
        for (int k = 0; k < c.visual_dim; ++k) {
          EXPECT_NEAR(regressed(k, t), expected_regressed(k, t), 1e-12 * (1 + centred.col(t).norm())) << "frame " << t;
        }
      }
    }
  }
}

// Streaming computes one frame at a time, batch inversion a whole utterance: within one
// kernel a frame's results must not depend on that, nor on the audio's memory layout.
TEST_P(AudioProjectionTest, AFrameAloneEqualsTheSameFrameInABatchBitForBit) {
  const Case c = GetParam();
  Random rng(7 + c.audio_dim);
  const Gaussian g = random_gaussian(rng, c);
  const AudioProjection projection = make_audio_projection(g.cholesky, g.regression, g.mean);
  const int frames = 21;  // two 8-frame tiles and a remainder
  const Eigen::MatrixXd padded = random_matrix(rng, frames + 5, c.audio_dim + 2);
  const auto audio = padded.block(3, 1, frames, c.audio_dim);  // outer stride ≠ T
  for (ProjectionKernel kernel : kernels_here()) {
    Eigen::VectorXd distances(frames);
    Eigen::MatrixXd regressed(c.visual_dim, frames);
    project_audio(projection, audio, distances, regressed, kernel);
    for (int t = 0; t < frames; ++t) {
      Eigen::VectorXd one_distance(1);
      Eigen::MatrixXd one_regressed(c.visual_dim, 1);
      const Eigen::MatrixXd frame = audio.row(t);
      project_audio(projection, frame, one_distance, one_regressed, kernel);
      EXPECT_EQ(one_distance[0], distances[t]) << "kernel " << static_cast<int>(kernel) << " frame " << t;
      EXPECT_EQ(one_regressed.col(0), regressed.col(t)) << "kernel " << static_cast<int>(kernel) << " frame " << t;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, AudioProjectionTest,
                         ::testing::Values(Case{121, 2}, Case{121, 3}, Case{13, 2}, Case{6, 2}, Case{1, 1},
                                           Case{33, 7}));

// The dispatch must take the AVX2 kernel wherever the CPU has it (else the speed the
// benchmark reports is not what users get), judged by the kernel's own flags list.
TEST(AudioProjection, FastestKernelIsAvx2WhereTheCpuHasIt) {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  bool found = false, avx2 = false, fma = false;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::string flag;
    while (words >> flag) {
      avx2 = avx2 || flag == "avx2";
      fma = fma || flag == "fma";
    }
    found = true;
    break;
  }
  if (!found) GTEST_SKIP() << "no /proc/cpuinfo flags line to judge the dispatch by";
#if defined(__x86_64__)
  EXPECT_EQ(fastest_projection_kernel() == ProjectionKernel::kAvx2Fma, avx2 && fma);
#else
  EXPECT_EQ(fastest_projection_kernel(), ProjectionKernel::kPortable);
#endif
  EXPECT_TRUE(projection_kernel_supported(fastest_projection_kernel()));
}

// compute_audio_terms on a whole random model: both kernels give the same terms up to
// rounding, and streaming's frame-at-a-time terms equal the batch ones exactly.
TEST(AudioProjection, AudioTermsAgreeAcrossKernelsAndFrameCounts) {
  const AvHmm av = test::random_av_hmm(3, 2, 33, 2, CovarianceType::kFull, 5);
  const ConditionalModel model = *make_conditional_model(av);
  const Eigen::MatrixXd audio = test::random_audio(av, 30, 6);
  const AudioTerms portable = *compute_audio_terms(model, audio, ProjectionKernel::kPortable);
  for (ProjectionKernel kernel : kernels_here()) {
    const AudioTerms batch = *compute_audio_terms(model, audio, kernel);
    EXPECT_TRUE(batch.weighted_audio_log_density.isApprox(portable.weighted_audio_log_density, 1e-13));
    EXPECT_TRUE(batch.conditional_means.isApprox(portable.conditional_means, 1e-13));
    AudioTerms streamed = batch;
    streamed.weighted_audio_log_density.setZero();
    streamed.conditional_means.setZero();
    for (int t = 0; t < audio.rows(); ++t) {
      ASSERT_TRUE(compute_audio_terms_at(model, audio.row(t), streamed, t, kernel).ok());
    }
    EXPECT_EQ(streamed.weighted_audio_log_density, batch.weighted_audio_log_density);
    EXPECT_EQ(streamed.conditional_means, batch.conditional_means);
  }
}

}  // namespace
}  // namespace avhmm
