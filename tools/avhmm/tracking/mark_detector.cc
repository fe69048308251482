#include "avhmm/tracking/mark_detector.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace avhmm::tracking {

namespace {

double hue_distance_deg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

double hue_of_rgb(double r, double g, double b) {
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
  if (c <= 0) return 0;
  double h;
  if (mx == r) h = std::fmod((g - b) / c, 6.0);
  else if (mx == g) h = (b - r) / c + 2;
  else h = (r - g) / c + 4;
  h *= 60;
  return h < 0 ? h + 360 : h;
}

}  // namespace

Result<double> parse_colour_hue(const std::string& text) {
  static const struct { const char* name; double hue; } kNames[] = {
      {"red", 0}, {"yellow", 60}, {"green", 120}, {"cyan", 180}, {"blue", 240}, {"magenta", 300}};
  for (const auto& n : kNames)
    if (text == n.name) return n.hue;
  if (text.size() == 7 && text[0] == '#') {
    char* end = nullptr;
    const long v = std::strtol(text.c_str() + 1, &end, 16);
    if (*end == '\0') {
      const double r = (v >> 16) & 255, g = (v >> 8) & 255, b = v & 255;
      if (std::max({r, g, b}) == std::min({r, g, b}))
        return Status::Error("--colour " + text + " is grey: a mark colour needs a hue");
      return hue_of_rgb(r, g, b);
    }
  }
  char* end = nullptr;
  const double hue = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0' && hue >= 0 && hue < 360) return hue;
  return Status::Error("--colour " + text +
                       " is not a colour: expected green, blue, cyan, magenta, yellow, red, #rrggbb or a hue in [0, 360)");
}

std::vector<Blob> detect_marks(const cv::Mat& bgr, const DetectorOptions& options) {
  assert(bgr.type() == CV_8UC3);
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV_FULL);  // 8-bit H in [0, 255] ↔ [0, 360)
  const ColourOptions& c = options.colour;
  cv::Mat mask(bgr.size(), CV_8U);
  for (int r = 0; r < hsv.rows; ++r) {
    const cv::Vec3b* p = hsv.ptr<cv::Vec3b>(r);
    uint8_t* m = mask.ptr<uint8_t>(r);
    for (int col = 0; col < hsv.cols; ++col) {
      const double h = p[col][0] * (360.0 / 256.0), s = p[col][1] / 255.0, v = p[col][2] / 255.0;
      m[col] = (s >= c.min_saturation && v >= c.min_value && hue_distance_deg(h, c.hue_deg) <= c.hue_tolerance_deg) ? 1 : 0;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int label = 1; label < n; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area < options.min_area_px || area > options.max_area_px) continue;
    const int m = options.margin_px;
    const int x0 = std::max(0, stats.at<int>(label, cv::CC_STAT_LEFT) - m);
    const int y0 = std::max(0, stats.at<int>(label, cv::CC_STAT_TOP) - m);
    const int x1 = std::min(bgr.cols - 1, stats.at<int>(label, cv::CC_STAT_LEFT) + stats.at<int>(label, cv::CC_STAT_WIDTH) - 1 + m);
    const int y1 = std::min(bgr.rows - 1, stats.at<int>(label, cv::CC_STAT_TOP) + stats.at<int>(label, cv::CC_STAT_HEIGHT) - 1 + m);
    // Local background b: per-channel median of the window's border; mark colour k: mean of
    // the blob's own pixels. A pixel p = α k + (1-α) b gives α by projection on k - b, so the
    // anti-aliased rim counts by the fraction of it the mark covers.
    std::vector<double> border[3];
    cv::Vec3d k(0, 0, 0);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        if (y == y0 || y == y1 || x == x0 || x == x1)
          for (int ch = 0; ch < 3; ++ch) border[ch].push_back(p[ch]);
        if (labels.at<int>(y, x) == label) k += cv::Vec3d(p[0], p[1], p[2]);
      }
    k /= static_cast<double>(area);
    cv::Vec3d b;
    for (int ch = 0; ch < 3; ++ch) {
      std::nth_element(border[ch].begin(), border[ch].begin() + border[ch].size() / 2, border[ch].end());
      b[ch] = border[ch][border[ch].size() / 2];
    }
    const cv::Vec3d kb = k - b;
    const double norm2 = kb.dot(kb);
    Blob blob;
    blob.area_px = area;
    if (norm2 < 100) {  // mark indistinguishable from its surroundings: fall back to the mask centroid
      blob.x = centroids.at<double>(label, 0);
      blob.y = centroids.at<double>(label, 1);
      blob.mass = area;
      blobs.push_back(blob);
      continue;
    }
    double sx = 0, sy = 0, sw = 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const int other = labels.at<int>(y, x);
        if (other != 0 && other != label) continue;  // a neighbouring blob inside the window
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        double alpha = (cv::Vec3d(p[0], p[1], p[2]) - b).dot(kb) / norm2;
        // Below ~0.1 it is compression noise on the background, not the mark's rim.
        alpha = alpha < 0.1 ? 0 : std::min(alpha, 1.5);
        sx += alpha * x;
        sy += alpha * y;
        sw += alpha;
      }
    blob.x = sx / sw;
    blob.y = sy / sw;
    blob.mass = sw;
    blobs.push_back(blob);
  }
  return blobs;
}

}  // namespace avhmm::tracking
