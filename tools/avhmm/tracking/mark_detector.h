// Finding coloured marks in one video frame (docs/tracking.md): threshold in HSV, connected
// components, then a subpixel centroid per blob weighted by how much of the mark's colour
// each pixel holds (its mixing fraction between the local background and the mark).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avhmm/common/result.h"

namespace avhmm::tracking {

// Which pixels can belong to a mark. Hue and saturation do not change with the overall
// brightness, so a lighting change moves only the value channel.
struct ColourOptions {
  double hue_deg = 120;             // mark colour's hue (0 red, 60 yellow, 120 green, 240 blue)
  double hue_tolerance_deg = 35;    // a pixel's hue within ± this of hue_deg
  double min_saturation = 0.35;     // HSV saturation in [0, 1]; skin is mostly below 0.6 but off-hue
  double min_value = 0.12;          // HSV value in [0, 1]: ignores near-black pixels, whose hue is noise
};

// "green", "blue", "cyan", "magenta", "yellow", "red", "#rrggbb" or a hue in degrees.
Result<double> parse_colour_hue(const std::string& text);

struct DetectorOptions {
  ColourOptions colour;
  double min_area_px = 8;     // smaller blobs are noise (sensor and compression speckle in dark areas)
  double max_area_px = 2500;  // larger ones are clothing or background, not a pen mark
  int margin_px = 3;          // the centroid window extends this far past the blob's mask
};

struct Blob {
  double x = 0, y = 0;  // subpixel centroid, pixels (0,0 = centre of the top-left pixel)
  double area_px = 0;   // pixels in the thresholded mask
  double mass = 0;      // sum of the mixing fractions (≈ the mark's area in pixels)
};

// Blobs of the mark colour in a BGR 8-bit frame, in no particular order.
std::vector<Blob> detect_marks(const cv::Mat& bgr, const DetectorOptions& options);

}  // namespace avhmm::tracking
