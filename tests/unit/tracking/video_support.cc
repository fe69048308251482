#include "tracking/video_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "avhmm/io/audio_file.h"

namespace avhmm::test {

namespace {

// Mouth opening in [0, 1] at frame t: two incommensurate raised cosines, like syllables.
double opening(double t, double phase) {
  return 0.5 * (0.5 - 0.5 * std::cos(2 * M_PI * t / 17 + phase)) + 0.5 * (0.5 - 0.5 * std::cos(2 * M_PI * t / 29 + 2 * phase));
}

cv::Mat render_face(int width, int height, double mouth_cx, double mouth_cy, double open) {
  cv::Mat img(height, width, CV_32FC3);
  // Backdrop: bluish grey with a vertical gradient; face: a skin ellipse, shaded from the left.
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double gy = static_cast<double>(y) / height;
      img.at<cv::Vec3f>(y, x) = cv::Vec3f(110 - 30 * gy, 95 - 20 * gy, 85 - 20 * gy);
    }
  const cv::Point2d centre(width / 2.0, height / 2.0 - 5);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double u = (x - centre.x) / (0.36 * width), v = (y - centre.y) / (0.52 * height);
      if (u * u + v * v > 1) continue;
      const double shade = 0.85 + 0.15 * (1 - (x - centre.x + 0.36 * width) / (0.72 * width));
      img.at<cv::Vec3f>(y, x) = cv::Vec3f(125 * shade, 160 * shade, 215 * shade);
    }
  // Eyes, nose shadow and lips (reddish, opening with the marks).
  for (int side : {-1, 1})
    cv::ellipse(img, cv::Point(static_cast<int>(centre.x + side * 35), static_cast<int>(centre.y - 35)), cv::Size(14, 6), 0, 0,
                360, cv::Scalar(60, 60, 70), -1, cv::LINE_AA);
  cv::ellipse(img, cv::Point(static_cast<int>(centre.x), static_cast<int>(centre.y + 5)), cv::Size(7, 12), 0, 0, 360,
              cv::Scalar(105, 135, 185), -1, cv::LINE_AA);
  cv::ellipse(img, cv::Point(static_cast<int>(mouth_cx), static_cast<int>(mouth_cy + 3 * open)),
              cv::Size(26, static_cast<int>(6 + 8 * open)), 0, 0, 360, cv::Scalar(90, 80, 175), -1, cv::LINE_AA);
  cv::ellipse(img, cv::Point(static_cast<int>(mouth_cx), static_cast<int>(mouth_cy + 3 * open)),
              cv::Size(18, static_cast<int>(1 + 6 * open)), 0, 0, 360, cv::Scalar(40, 30, 60), -1, cv::LINE_AA);
  return img;
}

// A disc of radius r centred at (cx, cy) (pixel centres at integers), coverage by the
// distance of each pixel centre to the rim: symmetric, so its centroid is (cx, cy).
void draw_dot(cv::Mat& img, double cx, double cy, double r, const cv::Vec3f& colour) {
  for (int y = static_cast<int>(std::floor(cy - r - 1)); y <= static_cast<int>(std::ceil(cy + r + 1)); ++y)
    for (int x = static_cast<int>(std::floor(cx - r - 1)); x <= static_cast<int>(std::ceil(cx + r + 1)); ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const double a = std::clamp(r + 0.5 - std::hypot(x - cx, y - cy), 0.0, 1.0);
      cv::Vec3f& p = img.at<cv::Vec3f>(y, x);
      p = p * static_cast<float>(1 - a) + colour * static_cast<float>(a);
    }
}

}  // namespace

TestVideo render_test_video(const std::string& path, const TestVideoOptions& o) {
  TestVideo out;
  out.path = path;
  const std::string silent = o.audio_rate_hz > 0 ? path + ".silent" + std::filesystem::path(path).extension().string() : path;
  const auto& f = o.fourcc;
  cv::VideoWriter writer(silent, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), o.frame_rate_hz,
                         cv::Size(o.width, o.height));
  if (!writer.isOpened()) {
    ADD_FAILURE() << "OpenCV cannot write " << f << " to " << silent;
    return out;
  }
  if (f == "MJPG") writer.set(cv::VIDEOWRITER_PROP_QUALITY, o.jpeg_quality);
  std::mt19937 rng(o.seed);
  std::normal_distribution<float> noise(0, static_cast<float>(o.noise_sigma));
  const double phase = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
  const int p = o.marks;
  out.truth.resize(o.frames, 2 * p);
  std::vector<double> envelope(o.frames);
  for (int t = 0; t < o.frames; ++t) {
    const double open = opening(t, phase);
    envelope[t] = open;
    // Head sway of a few pixels, mouth centre slightly below the middle.
    const double cx = o.width / 2.0 + o.sway_px * std::sin(2 * M_PI * t / o.sway_period_frames + phase), cy = o.height / 2.0 + 40 + 1.5 * std::sin(2 * M_PI * t / 45);
    cv::Mat img = render_face(o.width, o.height, cx, cy, open);
    for (int m = 0; m < p; ++m) {
      // Marks on an ellipse around the mouth, numbered counter-clockwise (as seen) from
      // 3 o'clock; the lower ones drop with the jaw, the corners come in.
      const double theta = 2 * M_PI * m / p + 0.15, s = std::sin(theta), c = std::cos(theta);
      const double x = cx + (42 - 5 * open) * c;
      const double y = cy - 22 * s + (s < 0 ? 14 * open * -s : -3 * open * s);
      out.truth(t, m) = x;
      out.truth(t, p + m) = y;
      bool hidden = false;
      for (const Occlusion& occ : o.occlusions) hidden |= occ.mark == m && t >= occ.first_frame && t <= occ.last_frame;
      draw_dot(img, x, y, o.dot_radius_px, cv::Vec3f(50, 190, 40));
      if (hidden)  // a fingertip over the mark
        cv::circle(img, cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))), 9,
                   cv::Scalar(120, 155, 210), -1, cv::LINE_AA);
    }
    const double ramp = std::clamp((t - o.lighting_start) / static_cast<double>(std::max(1, o.lighting_frames)), 0.0, 1.0);
    const float gain = static_cast<float>(1 + (o.lighting_gain - 1) * ramp);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        cv::Vec3f& px = img.at<cv::Vec3f>(y, x);
        for (int ch = 0; ch < 3; ++ch) px[ch] = px[ch] * gain + noise(rng);
      }
    cv::Mat bytes;
    img.convertTo(bytes, CV_8UC3);  // saturating
    writer.write(bytes);
  }
  writer.release();
  if (o.audio_rate_hz > 0) {
    // A voiced buzz whose loudness follows the mouth opening, plus a little noise.
    io::Audio audio;
    audio.sample_rate_hz = o.audio_rate_hz;
    const long n = std::lround(o.frames / o.frame_rate_hz * o.audio_rate_hz);
    std::normal_distribution<float> hiss(0, 0.01f);
    for (long i = 0; i < n; ++i) {
      const double t_s = i / o.audio_rate_hz;
      const double env = envelope[std::min<long>(o.frames - 1, static_cast<long>(t_s * o.frame_rate_hz))];
      double v = 0;
      for (int h = 1; h <= 6; ++h) v += std::sin(2 * M_PI * 120 * h * t_s) / h;
      audio.samples.push_back(static_cast<float>(0.25 * env * v) + hiss(rng));
    }
    const std::string wav = path + ".wav";
    EXPECT_TRUE(io::write_wav(wav, audio).ok());
    // MP4 holds no PCM: AAC there (its priming delay is what real files have too).
    const std::string codec = std::filesystem::path(path).extension() == ".mp4" ? "aac" : "pcm_s16le";
    const std::string command = "ffmpeg -nostdin -v error -y -i '" + silent + "' -i '" + wav +
                                "' -map 0:v -map 1:a -c:v copy -c:a " + codec + " '" + path + "'";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    std::filesystem::remove(silent);
    std::filesystem::remove(wav);
  }
  return out;
}

}  // namespace avhmm::test
