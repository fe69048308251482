// The Gaussian smoothing of estimated tracks against weights written out here, at the
// edges, with the streaming look-ahead cut, and its argument checks.
#include "avhmm/inversion/visual_smoothing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avhmm {
namespace {

TEST(VisualSmoothing, AnImpulseBecomesTheNormalisedKernel) {
  Eigen::MatrixXd track = Eigen::MatrixXd::Zero(2, 9);
  track(0, 4) = 1;    // impulse in the first component
  track.row(1).setConstant(3);  // a constant stays itself
  const Eigen::MatrixXd out = smooth_track(track, 1.0);
  // σ = 1: R = 2, weights 1, e^-1/2, e^-2 either side.
  const double a = std::exp(-0.5), b = std::exp(-2.0), z = 1 + 2 * a + 2 * b;
  EXPECT_NEAR(out(0, 4), 1 / z, 1e-15);
  EXPECT_NEAR(out(0, 3), a / z, 1e-15);
  EXPECT_NEAR(out(0, 5), a / z, 1e-15);
  EXPECT_NEAR(out(0, 2), b / z, 1e-15);
  EXPECT_NEAR(out(0, 6), b / z, 1e-15);
  EXPECT_EQ(out(0, 1), 0.0);
  EXPECT_EQ(out(0, 7), 0.0);
  for (int t = 0; t < 9; ++t) EXPECT_NEAR(out(1, t), 3.0, 1e-15);
}

TEST(VisualSmoothing, EdgesRenormaliseAndTheLookAheadIsCut) {
  Eigen::MatrixXd ramp(1, 6);
  ramp << 0, 1, 2, 3, 4, 5;
  const double a = std::exp(-0.5), b = std::exp(-2.0);
  Eigen::VectorXd v(1);
  // Frame 0 sees frames 0, 1, 2 only.
  smooth_frame(ramp, 0, 1.0, 2, v);
  EXPECT_NEAR(v[0], (0 + a * 1 + b * 2) / (1 + a + b), 1e-15);
  // A symmetric kernel keeps a ramp in the interior.
  smooth_frame(ramp, 2, 1.0, 2, v);
  EXPECT_NEAR(v[0], 2.0, 1e-15);
  // Streaming at lag 1: frames t−2 .. t+1.
  smooth_frame(ramp, 3, 1.0, 1, v);
  EXPECT_NEAR(v[0], (b * 1 + a * 2 + 3 + a * 4) / (b + 2 * a + 1), 1e-15);
  // Lag 0: the past only.
  smooth_frame(ramp, 3, 1.0, 0, v);
  EXPECT_NEAR(v[0], (b * 1 + a * 2 + 3) / (b + a + 1), 1e-15);
  // σ = 0 is the frame itself.
  smooth_frame(ramp, 3, 0.0, 5, v);
  EXPECT_EQ(v[0], 3.0);
  EXPECT_EQ(smooth_track(ramp, 0.0), ramp);
  EXPECT_EQ(smoothing_radius(0.0), 0);
  EXPECT_EQ(smoothing_radius(1.0), 2);
  EXPECT_EQ(smoothing_radius(1.2), 3);
}

TEST(VisualSmoothing, RefusesSigmasOutsideItsRange) {
  EXPECT_TRUE(validate_smoothing_sigma(0).ok());
  EXPECT_TRUE(validate_smoothing_sigma(kMaxSmoothingSigmaFrames).ok());
  for (double bad : {-0.5, kMaxSmoothingSigmaFrames + 1, std::nan(""), HUGE_VAL}) {
    const Status s = validate_smoothing_sigma(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("expected 0 (off)"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace avhmm
