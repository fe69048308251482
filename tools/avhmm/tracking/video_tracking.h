// Tracking the marks of a whole video file: decoding (OpenCV's videoio, FFmpeg underneath),
// detection per frame, identities over time, and the marks CSV of `avhmm track`
// (header frame,x1..xP,y1..yP; pixels; NaN where a mark is missing).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/tracking/mark_detector.h"
#include "avhmm/tracking/mark_tracker.h"

namespace avhmm::tracking {

struct VideoTrackOptions {
  DetectorOptions detector;
  TrackerOptions tracker;
  // Called every few frames with (frames done, frames expected or 0 when unknown).
  std::function<void(int, int)> progress;
};

struct VideoTrack {
  TrackResult track;
  double frame_rate_hz = 0;
  int width = 0, height = 0;
};

// Fails naming the file when it cannot be opened or decoded, and naming the frame and the
// blob count when the first frame does not show the expected marks.
Result<VideoTrack> track_video(const std::string& path, const VideoTrackOptions& options);

// Header frame,x1,…,xP,y1,…,yP.
std::vector<std::string> track_csv_header(int num_marks);
Status write_track_csv(const std::string& path, const TrackResult& track);

// The losses as CSV: mark (1-based), first_frame, last_frame, interpolated (1/0).
Status write_losses_csv(const std::string& path, const TrackResult& track);

// One line per loss: "mark 3: frames 40-43 lost (interpolated)".
std::vector<std::string> describe_losses(const TrackResult& track, int max_gap_frames);

// A marks template for InitialOrder::kTemplate: a CSV with columns x,y (one row per mark)
// or a track CSV (its first row).
Result<Eigen::MatrixX2d> read_marks_template(const std::string& path);

}  // namespace avhmm::tracking
