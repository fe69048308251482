// The tracking options `avhmm track` and `avhmm corpus import video` share (docs/tracking.md),
// so they are spelled and documented the same in both.
#pragma once

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "avhmm/tracking/video_tracking.h"
#include "commands.h"

namespace avhmm::cli {

struct TrackFlags {
  tracking::VideoTrackOptions options;
  std::string colour = "green", order = "angle", template_path;
  bool quiet = false;

  void add(CLI::App* c) {
    tracking::DetectorOptions& d = options.detector;
    tracking::TrackerOptions& t = options.tracker;
    c->add_option("--marks,-P", t.num_marks, "Number of marks P (0 = as many as the first frame shows)")->capture_default_str();
    c->add_option("--colour,--color", colour, "Mark colour: green, blue, cyan, magenta, yellow, red, #rrggbb or a hue in degrees")
        ->capture_default_str();
    c->add_option("--hue-tolerance", d.colour.hue_tolerance_deg, "Accepted hue distance (degrees)")->capture_default_str();
    c->add_option("--min-saturation", d.colour.min_saturation, "Least HSV saturation of a mark pixel (0..1)")->capture_default_str();
    c->add_option("--min-value", d.colour.min_value, "Least HSV value of a mark pixel (0..1)")->capture_default_str();
    c->add_option("--min-area", d.min_area_px, "Smallest mark (pixels)")->capture_default_str();
    c->add_option("--max-area", d.max_area_px, "Largest mark (pixels)")->capture_default_str();
    c->add_option("--order", order, "First-frame numbering: angle (counter-clockwise from 3 o'clock) or template")
        ->check(CLI::IsMember({"angle", "template"}))
        ->capture_default_str();
    c->add_option("--template", template_path, "Marks template for --order template: CSV x,y (one row per mark) or a track CSV");
    c->add_option("--gate", t.gate_px, "Largest distance from a mark's prediction to its blob (pixels)")->capture_default_str();
    c->add_option("--max-gap", t.max_gap_frames, "Longest loss (frames) that is interpolated; longer ones stay missing")
        ->capture_default_str();
    c->add_flag("--quiet,-q", quiet, "No progress on stderr");
  }

  // Call in the callback, before tracking.
  void resolve() {
    options.detector.colour.hue_deg = check(tracking::parse_colour_hue(colour));
    if (order == "template" || !template_path.empty()) {
      if (template_path.empty()) throw CommandFailure{"--order template needs --template FILE"};
      options.tracker.order = tracking::InitialOrder::kTemplate;
      options.tracker.template_xy = check(tracking::read_marks_template(template_path));
    }
    if (!quiet) {
      options.progress = [](int done, int total) {
        if (total > 0) std::fprintf(stderr, "\rtracking frame %d/%d", done, total);
        else std::fprintf(stderr, "\rtracking frame %d", done);
        if (done == total) std::fprintf(stderr, "\n");
      };
    }
  }
};

}  // namespace avhmm::cli
