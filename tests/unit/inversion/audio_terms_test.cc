// Inversion's audio terms (conditional_model.h) on a whole random model: both distance kernels
// give the same terms up to rounding, and streaming's frame-at-a-time terms equal the batch
// ones exactly.
#include <gtest/gtest.h>

#include <vector>

#include "avhmm/inversion/conditional_model.h"
#include "inversion/random_model_support.h"

namespace avhmm {
namespace {

TEST(AudioTerms, AgreeAcrossKernelsAndFrameCounts) {
  const AvHmm av = test::random_av_hmm(3, 2, 33, 2, CovarianceType::kFull, 5);
  const ConditionalModel model = *make_conditional_model(av);
  const Eigen::MatrixXd audio = test::random_audio(av, 30, 6);
  const AudioTerms portable = *compute_audio_terms(model, audio, ProjectionKernel::kPortable);
  for (ProjectionKernel kernel : supported_projection_kernels()) {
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
