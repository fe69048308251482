// FAPs → the mouth's shape (mouth_shape.h, eqs. 1 and 2).
#include "avhmm/fap/mouth_shape.h"

#include <algorithm>

namespace avhmm {
namespace {

// The value of FAP `preferred`, else of `fallback` (the same point on the other contour),
// else 0 (neutral).
double pick(const FapValues& faps, int preferred, int fallback) {
  if (faps.has(preferred)) return faps.get(preferred);
  return faps.get(fallback);
}

// a − b when both FAPs are present (a difference of one would be the other's value), else 0.
double difference(const FapValues& faps, int a, int b) {
  return faps.has(a) && faps.has(b) ? faps.get(a) - faps.get(b) : 0.0;
}

}  // namespace

MouthShape measure_mouth_shape(const FapValues& faps, const MouthScales& scales) {
  MouthShape s;
  s.jaw_drop = faps.get(3);
  s.jaw_thrust = faps.get(14);
  s.jaw_shift_right = faps.get(15);
  // (1) on the inner contour (contact happens there), outer as fallback.
  s.gap_mid = s.jaw_drop - pick(faps, 4, 51) - pick(faps, 5, 52);
  s.gap_left = s.jaw_drop - pick(faps, 8, 55) - pick(faps, 10, 57);
  s.gap_right = s.jaw_drop - pick(faps, 9, 56) - pick(faps, 11, 58);
  // Lip movement on the outer contour; a side is the mean of the midpoint and that side's
  // point, because an ARKit "Left" lip shape moves the lip from the middle to that corner.
  const double upper_down_mid = pick(faps, 51, 4), lower_up_mid = pick(faps, 52, 5);
  s.upper_raise_mid = -upper_down_mid;
  s.upper_raise_left = -0.5 * (upper_down_mid + pick(faps, 55, 8));
  s.upper_raise_right = -0.5 * (upper_down_mid + pick(faps, 56, 9));
  s.lower_drop_mid = -lower_up_mid;
  s.lower_drop_left = -0.5 * (lower_up_mid + pick(faps, 57, 10));
  s.lower_drop_right = -0.5 * (lower_up_mid + pick(faps, 58, 11));
  s.corner_out_left = pick(faps, 53, 6);
  s.corner_out_right = pick(faps, 54, 7);
  // (2)
  s.corner_raise_left = pick(faps, 59, 12) + scales.corner_jaw_follow * s.jaw_drop;
  s.corner_raise_right = pick(faps, 60, 13) + scales.corner_jaw_follow * s.jaw_drop;
  s.protrusion = 0.5 * (faps.get(16) + faps.get(17));
  s.lower_roll_in = difference(faps, 52, 5);
  s.upper_roll_in = difference(faps, 51, 4);
  s.chin_raise = faps.get(18);
  return s;
}

double mouth_opening(const MouthShape& shape, const MouthScales& scales) {
  return clamp_unit(shape.gap_mid / scales.lip_gap_fapu);
}

double mouth_contact(const MouthShape& shape, const MouthScales& scales) {
  return clamp_unit(1.0 - shape.gap_mid / scales.contact_band_fapu);
}

double mouth_rounding(const MouthShape& shape, const MouthScales& scales) {
  const double narrowing = -shape.corner_out_mean() / scales.corner_narrow_fapu;
  const double protrusion = shape.protrusion / scales.lip_protrusion_fapu;
  return clamp_unit(std::max(narrowing, protrusion));
}

double mouth_spread(const MouthShape& shape, const MouthScales& scales) {
  return clamp_unit(shape.corner_out_mean() / scales.corner_widen_fapu);
}

double mouth_press(const MouthShape& shape, const MouthScales& scales) {
  return clamp_unit(-shape.gap_mid / scales.lip_press_fapu);
}

}  // namespace avhmm
