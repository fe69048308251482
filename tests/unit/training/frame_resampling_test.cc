// Resampling tracked frames onto a constant frame-rate grid (core/avhmm/training/frame_resampling.h):
// exact (to rounding) on a motion linear in time whatever the jitter of the tracked times, a
// tracked time on the grid taken as it is, NaN across a gap wider than the limit, before the
// first and after the last tracked frame, and next to a missing frame; out-of-order times and
// other bad arguments are refused naming them. The constant-rate form holds the last frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "avhmm/training/frame_resampling.h"

namespace avhmm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rows (2 + 10 t, −3 t, 7) at the given times.
Eigen::MatrixXd linear_rows(const std::vector<double>& times) {
  Eigen::MatrixXd x(times.size(), 3);
  for (size_t i = 0; i < times.size(); ++i) x.row(i) << 2 + 10 * times[i], -3 * times[i], 7;
  return x;
}

TEST(ResampleTrackedFrames, ExactOnLinearMotionWithJitteredTimes) {
  std::vector<double> times;
  for (int i = 0; i < 60; ++i) times.push_back(-0.02 + i / 29.97 + 0.005 * std::sin(3.0 * i));
  auto out = resample_tracked_frames(times, linear_rows(times), 25, 0.1);
  ASSERT_TRUE(out.ok()) << out.message();
  const auto expected_frames = static_cast<Eigen::Index>(std::floor(times.back() * 25)) + 1;
  ASSERT_EQ(out->rows(), expected_frames);
  ASSERT_EQ(out->cols(), 3);
  for (Eigen::Index k = 0; k < out->rows(); ++k) {
    const double t = k / 25.0;
    EXPECT_NEAR((*out)(k, 0), 2 + 10 * t, 1e-12) << k;
    EXPECT_NEAR((*out)(k, 1), -3 * t, 1e-12) << k;
    EXPECT_NEAR((*out)(k, 2), 7, 1e-12) << k;
  }
}

TEST(ResampleTrackedFrames, GridTimesAreTakenAsTrackedAndGapsAreMissing) {
  // 0.2 and 0.32 lie on the 25 Hz grid (frames 5 and 8): taken as they are, gap or not.
  const std::vector<double> times = {0.01, 0.05, 0.09, 0.2, 0.32, 0.36};
  Eigen::MatrixXd x = linear_rows(times);
  x(1, 0) = 1e6;  // not on the line: frame 1 (0.04 s) lies between 0.01 and 0.05 and sees it
  auto out = resample_tracked_frames(times, x, 25, 0.1);
  ASSERT_TRUE(out.ok()) << out.message();
  ASSERT_EQ(out->rows(), 10);  // 0.36 · 25 = 9
  EXPECT_TRUE(out->row(0).array().isNaN().all()) << "before the first tracked frame";
  EXPECT_NEAR((*out)(1, 0), 0.25 * (2 + 10 * 0.01) + 0.75 * 1e6, 1e-6);
  EXPECT_NEAR((*out)(2, 1), -3 * 0.08, 1e-12);
  EXPECT_TRUE(out->row(3).array().isNaN().all()) << "0.12 s: 0.09 to 0.2 is wider than 0.1 s";
  EXPECT_TRUE(out->row(4).array().isNaN().all());
  EXPECT_EQ(out->row(5), x.row(3)) << "0.2 s is tracked";
  EXPECT_TRUE(out->row(6).array().isNaN().all()) << "0.2 to 0.32: a gap";
  EXPECT_TRUE(out->row(7).array().isNaN().all());
  EXPECT_EQ(out->row(8), x.row(4)) << "0.32 s is tracked";
  EXPECT_NEAR((*out)(9, 1), -3 * 0.36, 1e-12);
  // More frames than tracked: the later ones are missing.
  auto longer = resample_tracked_frames(times, x, 25, 0.1, 12);
  ASSERT_TRUE(longer.ok());
  ASSERT_EQ(longer->rows(), 12);
  EXPECT_TRUE(longer->bottomRows(2).array().isNaN().all());
  EXPECT_EQ(longer->row(9), out->row(9));
}

TEST(ResampleTrackedFrames, AMissingFrameMakesItsNeighboursMissing) {
  const std::vector<double> times = {0, 0.03, 0.06, 0.09, 0.12};
  Eigen::MatrixXd x = linear_rows(times);
  x.row(2).setConstant(kNaN);
  auto out = resample_tracked_frames(times, x, 25, 0.1);
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->rows(), 4);
  EXPECT_TRUE(out->row(0).allFinite());
  EXPECT_TRUE(out->row(1).array().isNaN().all());  // 0.04: between 0.03 and the missing 0.06
  EXPECT_TRUE(out->row(2).array().isNaN().all());  // 0.08: between the missing 0.06 and 0.09
  EXPECT_TRUE(out->row(3).allFinite());            // 0.12: tracked
}

TEST(ResampleTrackedFrames, RefusesBadArgumentsNamingThem) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 2);
  auto message = [&](const std::vector<double>& t, double rate, double gap, Eigen::Index frames = 0) {
    auto r = resample_tracked_frames(t, x, rate, gap, frames);
    return r.ok() ? std::string("ok") : r.message();
  };
  EXPECT_EQ(message({0, 0.1, 0.05}, 25, 0.1), "resampling: times[2] = 0.05 s is not after times[1] = 0.1 s; times must increase");
  EXPECT_EQ(message({0, 0.1, 0.1}, 25, 0.1), "resampling: times[2] = 0.1 s is not after times[1] = 0.1 s; times must increase");
  EXPECT_EQ(message({0, kNaN, 0.2}, 25, 0.1), "resampling: times[1] is not finite");
  EXPECT_EQ(message({0, 0.1}, 25, 0.1), "resampling: 3 tracked frames but 2 times, expected one time per frame");
  EXPECT_EQ(message({0, 0.1, 0.2}, 0, 0.1), "resampling: frame rate 0 Hz, expected a positive number");
  EXPECT_EQ(message({0, 0.1, 0.2}, 25, -1), "resampling: max gap -1 s, expected a positive number of seconds");
  EXPECT_EQ(message({-0.3, -0.2, -0.1}, 25, 0.2), "resampling: the last tracked time -0.1 s is before 0: no grid frame");
  EXPECT_EQ(message({-0.3, -0.2, -0.1}, 25, 0.2, 3), "ok");  // all missing, but asked for
}

TEST(ResampleConstantRate, InterpolatesAndHoldsTheLastFrame) {
  Eigen::MatrixXd x(3, 1);
  x << 0, 10, 20;
  const Eigen::MatrixXd out = resample_constant_rate(x, 10, 25, 7);  // t = 0, 0.04, …, 0.24 s
  const double expected[] = {0, 4, 8, 12, 16, 20, 20};
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(out(k, 0), expected[k], 1e-12) << k;
  x(1, 0) = kNaN;
  EXPECT_TRUE(std::isnan(resample_constant_rate(x, 10, 25, 7)(1, 0)));
}

TEST(AverageFrameRate, GapsAreLeftOutJitterAveragedAndRatesSnapped) {
  // 25 fps with frames 60-63 dropped (the interval 59 → 64 is a gap): 25, exactly.
  std::vector<double> dropped;
  for (int f = 0; f < 75; ++f)
    if (f < 60 || f > 63) dropped.push_back(f / 25.0);
  EXPECT_EQ(average_frame_rate(dropped).value(), 25);
  // NTSC, its times to the microsecond as the tracker writes them: 30000 / 1001.
  std::vector<double> ntsc;
  for (int f = 0; f < 90; ++f) ntsc.push_back(std::round(f * 1001 / 30000.0 * 1e6) / 1e6);
  EXPECT_EQ(average_frame_rate(ntsc).value(), 30000.0 / 1001);
  // A phone's: 29.5 fps on average, each frame up to 7 ms early or late: the mean rate, not snapped.
  std::vector<double> phone;
  for (int f = 0; f < 300; ++f) phone.push_back(f / 29.5 + 0.007 * std::sin(f * 2.3));
  const double rate = average_frame_rate(phone).value();
  EXPECT_NEAR(rate, 29.5, 0.01);
  EXPECT_NE(rate, 29.5);  // (299 intervals over 299 / 29.5 s ± 14 ms)
  EXPECT_NE(average_frame_rate({1.0}).message().find("expected at least 2"), std::string::npos);
  EXPECT_NE(average_frame_rate({0.0, 0.04, 0.04}).message().find("frame 2 at 0.04 s is not after frame 1"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
