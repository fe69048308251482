// FAPs → ARKit blendshape weights (the formulas are in blendshapes.h).
#include "avhmm/fap/blendshapes.h"

#include <algorithm>

namespace avhmm {

const std::array<const char*, kNumArkitBlendshapes>& arkit_blendshape_names() {
  static const std::array<const char*, kNumArkitBlendshapes> kNames = {
      "eyeBlinkLeft",     "eyeLookDownLeft",  "eyeLookInLeft",      "eyeLookOutLeft",      "eyeLookUpLeft",
      "eyeSquintLeft",    "eyeWideLeft",      "eyeBlinkRight",      "eyeLookDownRight",    "eyeLookInRight",
      "eyeLookOutRight",  "eyeLookUpRight",   "eyeSquintRight",     "eyeWideRight",        "jawForward",
      "jawRight",         "jawLeft",          "jawOpen",            "mouthClose",          "mouthFunnel",
      "mouthPucker",      "mouthRight",       "mouthLeft",         "mouthSmileLeft",      "mouthSmileRight",
      "mouthFrownLeft",   "mouthFrownRight",  "mouthDimpleLeft",    "mouthDimpleRight",    "mouthStretchLeft",
      "mouthStretchRight", "mouthRollLower",  "mouthRollUpper",     "mouthShrugLower",     "mouthShrugUpper",
      "mouthPressLeft",   "mouthPressRight",  "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
      "mouthUpperUpRight", "browDownLeft",    "browDownRight",      "browInnerUp",         "browOuterUpLeft",
      "browOuterUpRight", "cheekPuff",        "cheekSquintLeft",    "cheekSquintRight",    "noseSneerLeft",
      "noseSneerRight",   "tongueOut",
  };
  return kNames;
}

BlendshapeWeights faps_to_blendshapes(const FapValues& faps, const MouthScales& k) {
  const MouthShape s = measure_mouth_shape(faps, k);
  const double opening = mouth_opening(s, k), contact = mouth_contact(s, k), rounding = mouth_rounding(s, k);
  BlendshapeWeights w{};
  auto set = [&w](ArkitBlendshape b, double value) { w[static_cast<int>(b)] = clamp_unit(value); };
  using B = ArkitBlendshape;

  const double jaw_open = clamp_unit(s.jaw_drop / k.jaw_open_fapu);
  set(B::kJawOpen, jaw_open);
  set(B::kJawForward, s.jaw_thrust / k.jaw_thrust_fapu);
  set(B::kJawLeft, -s.jaw_shift_right / k.jaw_shift_fapu);
  set(B::kJawRight, s.jaw_shift_right / k.jaw_shift_fapu);
  // ARKit's mouthClose seals the lips against the open jaw; jaw_drop − gap is how far the
  // lips moved back toward each other after the jaw parted them. Never above jawOpen (rigs
  // make the lips pass through each other there).
  set(B::kMouthClose, std::min(jaw_open, clamp_unit((s.jaw_drop - s.gap_mid) / k.jaw_open_fapu)));
  // Rounded lips are a funnel when open ("oh", "w"), a pucker when nearly closed ("oo").
  set(B::kMouthFunnel, rounding * opening);
  set(B::kMouthPucker, rounding * (1 - opening));
  const double shift_left = 0.5 * (s.corner_out_left - s.corner_out_right);
  set(B::kMouthLeft, shift_left / k.mouth_shift_fapu);
  set(B::kMouthRight, -shift_left / k.mouth_shift_fapu);
  set(B::kMouthSmileLeft, s.corner_raise_left / k.corner_raise_fapu);
  set(B::kMouthSmileRight, s.corner_raise_right / k.corner_raise_fapu);
  set(B::kMouthFrownLeft, -s.corner_raise_left / k.corner_raise_fapu);
  set(B::kMouthFrownRight, -s.corner_raise_right / k.corner_raise_fapu);
  // mouthDimpleLeft/Right stay 0: a dimple pulls the corner backward (−z), and no lip or jaw
  // FAP moves a corner along z.
  set(B::kMouthStretchLeft, s.corner_out_left / k.corner_widen_fapu);
  set(B::kMouthStretchRight, s.corner_out_right / k.corner_widen_fapu);
  set(B::kMouthRollLower, s.lower_roll_in / k.lip_roll_fapu);
  set(B::kMouthRollUpper, s.upper_roll_in / k.lip_roll_fapu);
  // A shrug pushes the closed lips up (mentalis): the chin boss rising, or the lower lip
  // rising on the jaw while the lips touch (it then carries the upper lip with it).
  set(B::kMouthShrugLower, std::max(clamp_unit(s.chin_raise / k.chin_raise_fapu),
                                    contact * clamp_unit(-s.lower_drop_mid / k.lower_lip_drop_fapu)));
  set(B::kMouthShrugUpper, contact * clamp_unit(s.upper_raise_mid / k.upper_lip_raise_fapu));
  set(B::kMouthPressLeft, -s.gap_left / k.lip_press_fapu);
  set(B::kMouthPressRight, -s.gap_right / k.lip_press_fapu);
  set(B::kMouthLowerDownLeft, s.lower_drop_left / k.lower_lip_drop_fapu);
  set(B::kMouthLowerDownRight, s.lower_drop_right / k.lower_lip_drop_fapu);
  // An upper lip raised with the lips apart shows the teeth (upperUp); with them touching it
  // is the shrug above.
  set(B::kMouthUpperUpLeft, (1 - contact) * clamp_unit(s.upper_raise_left / k.upper_lip_raise_fapu));
  set(B::kMouthUpperUpRight, (1 - contact) * clamp_unit(s.upper_raise_right / k.upper_lip_raise_fapu));
  return w;
}

}  // namespace avhmm
