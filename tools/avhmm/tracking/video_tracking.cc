#include "avhmm/tracking/video_tracking.h"

#include <cmath>
#include <filesystem>

#include <opencv2/videoio.hpp>

#include "avhmm/io/csv_table.h"

namespace avhmm::tracking {

Result<VideoTrack> track_video(const std::string& path, const VideoTrackOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Status::Error(path + ": no such file");
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  if (!capture.isOpened())
    return Status::Error(path + ": cannot be opened as a video (not a video file, or a codec FFmpeg cannot decode)");
  VideoTrack out;
  out.frame_rate_hz = capture.get(cv::CAP_PROP_FPS);
  if (!(out.frame_rate_hz > 0 && out.frame_rate_hz <= 1000))
    return Status::Error(path + ": the video reports no usable frame rate (" + std::to_string(out.frame_rate_hz) + ")");
  const int expected = std::max(0, static_cast<int>(capture.get(cv::CAP_PROP_FRAME_COUNT)));
  auto tracker = MarkTracker::create(options.tracker);
  if (!tracker.ok()) return tracker.status();
  cv::Mat frame;
  while (capture.read(frame)) {
    if (frame.empty()) break;
    if (frame.type() != CV_8UC3) return Status::Error(path + ": frame " + std::to_string(tracker->frames()) + " is not 8-bit colour");
    if (tracker->frames() == 0) {
      out.width = frame.cols;
      out.height = frame.rows;
    }
    const Status s = tracker->add_frame(detect_marks(frame, options.detector));
    if (!s.ok()) return Status::Error(path + ": " + s.message());
    if (options.progress && tracker->frames() % 100 == 0) options.progress(tracker->frames(), expected);
  }
  if (tracker->frames() == 0) return Status::Error(path + ": no video frame could be decoded");
  if (options.progress) options.progress(tracker->frames(), tracker->frames());
  out.track = tracker->finish();
  return out;
}

std::vector<std::string> track_csv_header(int num_marks) {
  std::vector<std::string> header = {"frame"};
  for (const char* axis : {"x", "y"})
    for (int m = 1; m <= num_marks; ++m) header.push_back(axis + std::to_string(m));
  return header;
}

Status write_track_csv(const std::string& path, const TrackResult& track) {
  io::CsvTable table;
  table.header = track_csv_header(track.num_marks());
  table.values.resize(track.num_frames(), 1 + track.positions.cols());
  for (int t = 0; t < track.num_frames(); ++t) {
    table.values(t, 0) = t;
    table.values.row(t).tail(track.positions.cols()) = track.positions.row(t);
  }
  return io::write_csv(path, table);
}

Status write_losses_csv(const std::string& path, const TrackResult& track) {
  io::CsvTable table;
  table.header = {"mark", "first_frame", "last_frame", "interpolated"};
  table.values.resize(static_cast<Eigen::Index>(track.losses.size()), 4);
  for (size_t i = 0; i < track.losses.size(); ++i) {
    const TrackLoss& l = track.losses[i];
    table.values.row(static_cast<Eigen::Index>(i)) << l.mark + 1, l.first_frame, l.last_frame, l.interpolated ? 1 : 0;
  }
  return io::write_csv(path, table);
}

std::vector<std::string> describe_losses(const TrackResult& track, int max_gap_frames) {
  std::vector<std::string> lines;
  for (const TrackLoss& l : track.losses) {
    std::string line = "mark " + std::to_string(l.mark + 1) + ": ";
    line += l.first_frame == l.last_frame ? "frame " + std::to_string(l.first_frame)
                                          : "frames " + std::to_string(l.first_frame) + "-" + std::to_string(l.last_frame);
    line += " lost (";
    if (l.interpolated) line += "interpolated)";
    else if (l.last_frame + 1 == track.num_frames()) line += "missing: lost until the end)";
    else line += "missing: longer than --max-gap " + std::to_string(max_gap_frames) + ")";
    lines.push_back(line);
  }
  return lines;
}

Result<Eigen::MatrixX2d> read_marks_template(const std::string& path) {
  auto table = io::read_csv(path);
  if (!table.ok()) return table.status();
  const auto& h = table->header;
  const Eigen::MatrixXd& v = table->values;
  if (h.size() == 2 && h[0] == "x" && h[1] == "y") {
    if (v.rows() == 0) return Status::Error(path + ": the template has no marks");
    return Eigen::MatrixX2d(v);
  }
  if (h.size() >= 3 && h[0] == "frame" && (h.size() - 1) % 2 == 0) {
    const int p = static_cast<int>(h.size() - 1) / 2;
    if (h != track_csv_header(p)) return Status::Error(path + ": header is neither x,y nor frame,x1..xP,y1..yP");
    if (v.rows() == 0) return Status::Error(path + ": the template track has no rows");
    Eigen::MatrixX2d xy(p, 2);
    for (int m = 0; m < p; ++m) xy.row(m) << v(0, 1 + m), v(0, 1 + p + m);
    if (!xy.allFinite()) return Status::Error(path + ": the template's first row has missing marks");
    return xy;
  }
  return Status::Error(path + ": header is neither x,y nor frame,x1..xP,y1..yP");
}

}  // namespace avhmm::tracking
