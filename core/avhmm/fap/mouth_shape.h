// The mouth's shape read off one frame's lip and jaw FAPs (3–18, 51–60): jaw drop, lip gap,
// lip raise/drop, corner spread and raise, protrusion, lip roll — the few signed numbers
// from which faps_to_blendshapes (blendshapes.h) and faps_to_visemes (visemes.h) are made.
// Everything stays in FAPU (MNS for vertical and depth, MW for lateral), so it does not
// depend on the face's size; docs/blendshapes.md has the table and the reasons.
//
// Geometry (docs/blendshapes.md; +y up, lower-lip FAPs 5, 10, 11, 52, 57, 58 are relative to
// the jaw, fap_compute.h): the inner lip gap opens by the jaw drop and closes as the upper
// lip comes down and the lower lip comes up on the jaw:
//   gap = FAP3 − upper_lip_down − lower_lip_up        (e.g. mid: FAP3 − FAP4 − FAP5)   (1)
// gap = 0 is the neutral face's lip contour; gap < 0 is lips pressed beyond it.
// A lip corner sits between both lips, so it rides down part of the way with the jaw;
//   corner_raise = FAP59 + corner_jaw_follow · FAP3                                   (2)
// is its raise relative to where the jaw carries it (smile > 0, frown < 0).
//
// Absent FAPs count as 0 (the neutral face). Where a quantity exists on both contours the
// outer (visible) one is used for lip movement and the inner one for the gap and contact,
// each falling back to the other contour when its FAP is absent.
#pragma once

#include "avhmm/fap/fap_values.h"

namespace avhmm {

// Saturation points (the FAPU at which a weight reaches 1) and the corner's jaw coupling.
// Data-driven ones are the 99th percentile (1st for closures) of the real-valued FAPs that
// models/default gives by batch inversion of 80 GRID s1 utterances (every 5th of 400;
// 6000 frames), so the widest speech frames of that model reach 1; HMM inversion averages,
// so these are far below the standard's ranges (open_jaw ≤ 1080). Shapes GRID speech hardly
// moves get a physical excursion instead (MNS0 ≈ 20 mm, MW0 ≈ 50 mm for an adult), so the
// model's noise on them stays near 0.
struct MouthScales {
  double jaw_open_fapu = 300;         // FAP 3, p99 298 (max 389)
  double lip_gap_fapu = 430;          // inner gap (1), p99 431: "fully open" for the split funnel/pucker and visemes
  double lip_press_fapu = 100;        // −gap (1); the tightest closure seen is −111 (p1 −48; silence sits near −23)
  double contact_band_fapu = 50;      // gap below which the lips count as touching (~1 mm), fading to 0 at this gap
  double lower_lip_drop_fapu = 120;   // lower lip down relative to the jaw, side mean of 52 and 57: p99 117
  double upper_lip_raise_fapu = 40;   // upper lip up, side mean of 51 and 55: p99 38
  double corner_jaw_follow = 0.4;     // (2): least-squares slope of FAP 59/60 (12/13) on FAP 3, 0.40 (0.42)
  double corner_widen_fapu = 20;      // outer corner outward (53, 54), mean of both: p99 19
  double corner_narrow_fapu = 16;     // the same inward: p1 −16
  // Physical (GRID is 2-D and speech hardly moves these):
  double jaw_thrust_fapu = 400;       // FAP 14, ~8 mm of jaw protrusion
  double jaw_shift_fapu = 200;        // FAP 15, ~10 mm sideways
  double mouth_shift_fapu = 250;      // both corners the same way, a quarter of the mouth's width
  double lip_protrusion_fapu = 300;   // FAPs 16/17, ~6 mm forward (a rounded "oo")
  double lip_roll_fapu = 200;         // red lip hidden by rolling in, ~4 mm
  double chin_raise_fapu = 200;       // FAP 18, ~4 mm
  // (2) either way, ~4 mm (a clear smile lifts the corners 5–10 mm). Not the data's p1/p99
  // (−50 / +36): what (2) leaves of speech is no expression, and stays ≤ 0.25 this way.
  double corner_raise_fapu = 200;
};

// Left/right are the face's own (MPEG-4 +x, and ARKit's eyeBlinkLeft closes the subject's
// left eye). All in FAPU, signed; see (1), (2).
struct MouthShape {
  double jaw_drop = 0;           // FAP 3
  double jaw_thrust = 0;         // FAP 14
  double jaw_shift_right = 0;    // FAP 15 (toward the face's right)
  double gap_left = 0, gap_mid = 0, gap_right = 0;   // (1), inner contour (8/10, 4/5, 9/11)
  double upper_raise_left = 0, upper_raise_mid = 0, upper_raise_right = 0;  // −(51 + 55)/2, −51, −(51 + 56)/2
  double lower_drop_left = 0, lower_drop_mid = 0, lower_drop_right = 0;     // −(52 + 57)/2, −52, −(52 + 58)/2
  double corner_out_left = 0, corner_out_right = 0;      // 53, 54 (MW)
  double corner_raise_left = 0, corner_raise_right = 0;  // (2) with 59, 60
  double protrusion = 0;         // (16 + 17) / 2
  double lower_roll_in = 0;      // FAP52 − FAP5: the outer lower contour moved up toward the inner
  double upper_roll_in = 0;      // FAP51 − FAP4: the outer upper contour moved down toward the inner
  double chin_raise = 0;         // FAP 18

  double corner_out_mean() const { return 0.5 * (corner_out_left + corner_out_right); }
};

MouthShape measure_mouth_shape(const FapValues& faps, const MouthScales& scales = {});

// Normalised summaries in [0, 1] the blendshapes and visemes share.
double mouth_opening(const MouthShape& shape, const MouthScales& scales);   // gap_mid⁺ / lip_gap
double mouth_contact(const MouthShape& shape, const MouthScales& scales);   // 1 − gap_mid⁺ / contact_band
double mouth_rounding(const MouthShape& shape, const MouthScales& scales);  // max(narrowing, protrusion)
double mouth_spread(const MouthShape& shape, const MouthScales& scales);    // corner_out_mean⁺ / corner_widen
double mouth_press(const MouthShape& shape, const MouthScales& scales);     // (−gap_mid)⁺ / lip_press

// min(max(x, 0), 1), and 0 for NaN (an absent value never becomes a NaN weight).
inline double clamp_unit(double x) { return x > 0 ? (x < 1 ? x : 1.0) : 0.0; }

}  // namespace avhmm
