// The tracker's parts against independent answers: the Hungarian assignment against brute
// force, the Kalman prediction against a straight line, subpixel centroids of rendered
// dots, and whole generated videos against their known trajectories (median error,
// identities, lost frames where a mark was covered).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <numeric>
#include <random>

#include "avhmm/tracking/assignment.h"
#include "avhmm/tracking/kalman.h"
#include "avhmm/tracking/mark_detector.h"
#include "avhmm/tracking/video_tracking.h"
#include "tracking/video_support.h"

namespace avhmm::tracking {
namespace {

namespace fs = std::filesystem;

// The least total (matched costs + unmatched rows' miss costs) over every assignment, by
// recursion over the rows.
double brute_force(const Eigen::MatrixXd& cost, const std::vector<double>& miss, int row, std::vector<bool>& used) {
  if (row == cost.rows()) return 0;
  double best = miss[row] + brute_force(cost, miss, row + 1, used);
  for (int c = 0; c < cost.cols(); ++c) {
    if (used[c] || !std::isfinite(cost(row, c))) continue;
    used[c] = true;
    best = std::min(best, cost(row, c) + brute_force(cost, miss, row + 1, used));
    used[c] = false;
  }
  return best;
}

TEST(Assignment, EqualsBruteForceOnRandomGatedProblems) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 5, cols = (trial / 5) % 7;
    Eigen::MatrixXd cost(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) cost(i, j) = u(rng) < 0.3 ? std::numeric_limits<double>::infinity() : u(rng);
    std::vector<double> miss(rows);
    for (double& m : miss) m = trial % 3 == 0 ? 10.0 : 0.6 * u(rng);
    const std::vector<int> match = assign_min_cost(cost, miss);
    double total = 0;
    std::vector<int> used;
    for (int i = 0; i < rows; ++i) {
      if (match[i] < 0) {
        total += miss[i];
        continue;
      }
      ASSERT_TRUE(std::isfinite(cost(i, match[i])));
      ASSERT_EQ(std::count(used.begin(), used.end(), match[i]), 0) << "column used twice";
      used.push_back(match[i]);
      total += cost(i, match[i]);
    }
    std::vector<bool> taken(cols, false);
    ASSERT_NEAR(total, brute_force(cost, miss, 0, taken), 1e-9) << "trial " << trial;
  }
}

TEST(Assignment, ALostMarkDoesNotPushANeighbourOffItsBlob) {
  // Mark 0 lost its blob; mark 1 sits on blob 0 (0.5 px), mark 2 on blob 1; blob 0 is also
  // within mark 0's gate (31 px). Stealing it would cost 31 + 31 + a miss, not 10 + 1.
  Eigen::MatrixXd cost(3, 2);
  const double inf = std::numeric_limits<double>::infinity();
  cost << 31, inf, 0.5, 31, inf, 0.5;
  EXPECT_EQ(assign_min_cost(cost, {10, 10, 10}), (std::vector<int>{-1, 0, 1}));
}

TEST(Kalman, PredictsAStraightLineExactlyOnceConverged) {
  ConstantVelocityKalman k(Eigen::Vector2d(10, 20), KalmanOptions{});
  for (int t = 1; t <= 40; ++t) {
    k.predict();
    k.update(Eigen::Vector2d(10 + 2.0 * t, 20 - 0.5 * t));
  }
  k.predict();
  EXPECT_NEAR(k.position().x(), 10 + 2.0 * 41, 1e-3);
  EXPECT_NEAR(k.position().y(), 20 - 0.5 * 41, 1e-3);
  EXPECT_NEAR(k.velocity().x(), 2.0, 1e-3);
}

TEST(Detector, SubpixelCentroidOfADotOnAGradient) {
  // Exact coverage discs (no compression): the mixing-fraction centroid recovers the centre
  // even on a shaded background, where a plain thresholded centroid is off by up to 0.5 px.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> frac(0, 1);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat img(60, 60, CV_8UC3);
    const double cx = 30 + frac(rng), cy = 28 + frac(rng), r = 3.2;
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 60; ++x) {
        const double a = std::clamp(r + 0.5 - std::hypot(x - cx, y - cy), 0.0, 1.0);
        const cv::Vec3d bg(120 + x, 150 + 0.5 * y, 210), mark(50, 190, 40);
        const cv::Vec3d p = bg * (1 - a) + mark * a;
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(p[0]), cv::saturate_cast<uint8_t>(p[1]),
                                            cv::saturate_cast<uint8_t>(p[2]));
      }
    const std::vector<Blob> blobs = detect_marks(img, DetectorOptions{});
    ASSERT_EQ(blobs.size(), 1u);
    worst = std::max(worst, std::hypot(blobs[0].x - cx, blobs[0].y - cy));
  }
  EXPECT_LT(worst, 0.1);
}

TEST(Colour, NamesHexAndDegrees) {
  EXPECT_DOUBLE_EQ(*parse_colour_hue("green"), 120);
  EXPECT_NEAR(*parse_colour_hue("#0000ff"), 240, 1e-9);
  EXPECT_NEAR(*parse_colour_hue("#ff8000"), 30.1, 0.1);
  EXPECT_DOUBLE_EQ(*parse_colour_hue("200"), 200);
  EXPECT_FALSE(parse_colour_hue("#808080").ok());
  EXPECT_NE(parse_colour_hue("purplish").message().find("not a colour"), std::string::npos);
}

struct Accuracy {
  double median_error = 0;
  int swaps = 0;  // measured frames whose nearest true mark is another one
};

Accuracy score(const TrackResult& track, const Eigen::MatrixXd& truth) {
  Accuracy a;
  const int p = track.num_marks();
  std::vector<double> errors;
  for (int t = 0; t < track.num_frames(); ++t)
    for (int m = 0; m < p; ++m) {
      if (track.state[t][m] != MarkState::kMeasured) continue;
      const double x = track.positions(t, m), y = track.positions(t, p + m);
      errors.push_back(std::hypot(x - truth(t, m), y - truth(t, p + m)));
      int nearest = 0;
      for (int k = 1; k < p; ++k)
        if (std::hypot(x - truth(t, k), y - truth(t, p + k)) < std::hypot(x - truth(t, nearest), y - truth(t, p + nearest)))
          nearest = k;
      a.swaps += nearest != m;
    }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  a.median_error = errors[errors.size() / 2];
  return a;
}

class GeneratedVideo : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("avhmm-tracker-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(GeneratedVideo, MedianErrorBelowAThirdPixelNoSwapsLossesWhereOccluded) {
  test::TestVideoOptions o;
  o.fourcc = GetParam();
  o.occlusions = {{2, 30, 33}, {4, 60, 74}};  // a short loss (interpolated) and a long one
  const std::string path = (dir_ / (o.fourcc == "MJPG" ? "face.avi" : "face.mp4")).string();
  const test::TestVideo video = test::render_test_video(path, o);
  ASSERT_EQ(video.truth.rows(), o.frames);
  VideoTrackOptions options;
  options.tracker.num_marks = o.marks;
  auto tracked = track_video(path, options);
  ASSERT_TRUE(tracked.ok()) << tracked.message();
  const TrackResult& track = tracked->track;
  ASSERT_EQ(track.num_frames(), o.frames);
  EXPECT_NEAR(tracked->frame_rate_hz, 30, 1e-6);
  const Accuracy a = score(track, video.truth);
  EXPECT_LE(a.median_error, 0.3) << o.fourcc;
  EXPECT_EQ(a.swaps, 0);
  ASSERT_EQ(track.losses.size(), 2u) << ::testing::PrintToString(describe_losses(track, 8));
  EXPECT_EQ(track.losses[0].mark, 2);
  EXPECT_EQ(track.losses[0].first_frame, 30);
  EXPECT_EQ(track.losses[0].last_frame, 33);
  EXPECT_TRUE(track.losses[0].interpolated);
  EXPECT_EQ(track.losses[1].mark, 4);
  EXPECT_EQ(track.losses[1].first_frame, 60);
  EXPECT_EQ(track.losses[1].last_frame, 74);
  EXPECT_FALSE(track.losses[1].interpolated);  // 15 frames > --max-gap 8: left missing
  EXPECT_TRUE(std::isnan(track.positions(67, 4)));
  // The interpolated frames lie near the truth (the mark moves smoothly).
  for (int t = 30; t <= 33; ++t) EXPECT_LT(std::hypot(track.positions(t, 2) - video.truth(t, 2), track.positions(t, 8) - video.truth(t, 8)), 3.0);
  std::printf("%s: median error %.3f px over %d frames\n", o.fourcc.c_str(), a.median_error, track.num_frames());
}

TEST_F(GeneratedVideo, FastHeadMotionKeepsIdentities) {
  // The head sways ±60 px with a 30-frame period: up to 12.6 px per frame, more than the
  // 10 px gate and more than the first frames' velocity estimate knows: the common head
  // shift of the predictions has to find the marks.
  test::TestVideoOptions o;
  o.frames = 60;
  o.sway_px = 60;
  o.sway_period_frames = 30;
  const test::TestVideo video = test::render_test_video((dir_ / "sway.avi").string(), o);
  VideoTrackOptions options;
  options.tracker.num_marks = o.marks;
  auto tracked = track_video(video.path, options);
  ASSERT_TRUE(tracked.ok()) << tracked.message();
  const Accuracy a = score(tracked->track, video.truth);
  EXPECT_TRUE(tracked->track.losses.empty()) << ::testing::PrintToString(describe_losses(tracked->track, 8));
  EXPECT_EQ(a.swaps, 0);
  EXPECT_LE(a.median_error, 0.3);
  double fastest = 0;
  for (int t = 1; t < o.frames; ++t) fastest = std::max(fastest, std::abs(video.truth(t, 0) - video.truth(t - 1, 0)));
  EXPECT_GT(fastest, options.tracker.gate_px);  // the test is as hard as it says
}

INSTANTIATE_TEST_SUITE_P(Codecs, GeneratedVideo, ::testing::Values("MJPG", "mp4v"));

}  // namespace
}  // namespace avhmm::tracking
