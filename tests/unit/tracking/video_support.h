// Test videos for the tracker (not shipped data): a face-like picture with P coloured dots
// moving along known trajectories around the mouth, sensor noise and lossy compression
// (OpenCV's VideoWriter), optional occlusions of single marks and a lighting change, and
// optionally a synthetic sound track muxed in by ffmpeg.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace avhmm::test {

struct Occlusion {
  int mark = 0;  // 0-based, in angle order (mark 0 at 3 o'clock, counter-clockwise)
  int first_frame = 0, last_frame = 0;
};

struct TestVideoOptions {
  int width = 320, height = 240;
  int frames = 90;
  double frame_rate_hz = 30;
  int marks = 6;                 // P; 0 renders the face without marks
  double dot_radius_px = 3.2;
  std::string fourcc = "MJPG";   // MJPG (AVI) or mp4v (MPEG-4 part 2)
  double jpeg_quality = 75;      // MJPG only
  double noise_sigma = 2.0;      // grey levels of sensor noise before compression
  std::vector<Occlusion> occlusions;
  int lighting_start = 40, lighting_frames = 10;  // gain ramps from 1 to lighting_gain
  double lighting_gain = 0.7;
  double sway_px = 4;            // head sway amplitude (x), and its period
  double sway_period_frames = 70;
  unsigned seed = 1;             // trajectory phases, noise
  double audio_rate_hz = 0;      // > 0: mux a synthetic sound track at this rate
};

struct TestVideo {
  std::string path;
  Eigen::MatrixXd truth;  // [T, 2P] x_1..x_P, y_1..y_P: dot centres, pixels
};

// Writes `path` (extension .avi for MJPG, .mp4 for mp4v); returns the true positions.
// Fails the current test (ADD_FAILURE) and returns an empty truth when writing fails.
TestVideo render_test_video(const std::string& path, const TestVideoOptions& options);

}  // namespace avhmm::test
