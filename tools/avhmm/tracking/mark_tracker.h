// Keeping the identities of P marks over a video (docs/tracking.md): the first frame's
// blobs are numbered (by angle around their centroid, or by a template), then each frame's
// blobs are matched to the marks' Kalman predictions, shifted by the head's common motion,
// by a gated minimum-cost assignment (a second pass re-acquires marks that were lost).
// A mark with no blob in its gate is lost for that frame; after the last frame, losses of
// at most max_gap_frames between two seen frames are interpolated linearly, longer ones are
// left missing (NaN), and every loss is reported.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/tracking/kalman.h"
#include "avhmm/tracking/mark_detector.h"

namespace avhmm::tracking {

enum class InitialOrder {
  kAngle,     // counter-clockwise as seen (image y down), starting at 3 o'clock, around the centroid
  kTemplate,  // the nearest template mark after matching centroids and spread
};

struct TrackerOptions {
  int num_marks = 0;  // P; 0 = as many as the first frame has
  InitialOrder order = InitialOrder::kAngle;
  Eigen::MatrixX2d template_xy;  // [P, 2] for kTemplate, pixels (only the shape matters)
  double gate_px = 10;           // largest prediction-to-blob distance accepted
  double gate_growth_px = 3;     // added to a lost mark's gate per lost frame (re-acquisition)
  int max_gap_frames = 8;        // longest loss that is interpolated
  KalmanOptions kalman;
};

enum class MarkState { kMeasured = 0, kInterpolated = 1, kMissing = 2 };

struct TrackLoss {
  int mark = 0;         // 0-based
  int first_frame = 0;  // inclusive
  int last_frame = 0;   // inclusive
  bool interpolated = false;
};

struct TrackResult {
  Eigen::MatrixXd positions;            // [T, 2P]: x_1..x_P, y_1..y_P (pixels; NaN = missing)
  std::vector<std::vector<MarkState>> state;  // [T][P]
  std::vector<TrackLoss> losses;        // in order of mark, then frame
  long extra_blobs = 0;                 // blobs matched to no mark, over all frames

  int num_frames() const { return static_cast<int>(positions.rows()); }
  int num_marks() const { return static_cast<int>(positions.cols() / 2); }
};

class MarkTracker {
 public:
  // Fails on a template whose size disagrees with num_marks, or negative gates/gaps.
  static Result<MarkTracker> create(const TrackerOptions& options);
  // Frame numbers are consecutive from 0. The first frame must show exactly P blobs
  // ("frame 0: found 3 marks, expected 5 …").
  Status add_frame(const std::vector<Blob>& blobs);
  int frames() const { return frames_; }
  int num_marks() const { return static_cast<int>(filters_.size()); }
  // Interpolates short losses and lists every loss.
  TrackResult finish() const;

 private:
  explicit MarkTracker(const TrackerOptions& options) : options_(options) {}
  Status initialise(const std::vector<Blob>& blobs);

  TrackerOptions options_;
  int frames_ = 0;
  std::vector<ConstantVelocityKalman> filters_;
  std::vector<int> lost_for_;                 // [P] consecutive frames unseen
  std::vector<Eigen::VectorXd> rows_;         // per frame [2P], NaN where unseen
  long extra_blobs_ = 0;
};

}  // namespace avhmm::tracking
