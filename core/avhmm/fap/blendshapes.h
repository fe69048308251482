// FAPs → Apple ARKit blendshape weights: the 52 names avatars rigged for ARKit (Ready Player
// Me, VRoid's ARKit sets, Live Link Face) move their faces by. The jaw and mouth ones come
// from the mouth's shape (mouth_shape.h); the rest (eyes, brows, cheeks, nose, tongue) are 0,
// as the lip and jaw FAPs say nothing about them. Weights are in [0, 1]; the neutral face
// (all FAPs 0) gives all 0. Per blendshape, with w(x) = min(max(x, 0), 1) and the scales of
// MouthScales (docs/blendshapes.md has the reasons):
//   jawOpen          w(jaw_drop / jaw_open)
//   jawForward       w(jaw_thrust / jaw_thrust)         jawLeft/Right  w(∓jaw_shift_right / jaw_shift)
//   mouthClose       min(jawOpen, w((jaw_drop − gap_mid) / jaw_open))   lips sealed against an open jaw
//   mouthFunnel      rounding · opening                 mouthPucker    rounding · (1 − opening)
//   mouthLeft/Right  w(±(corner_out_left − corner_out_right) / 2 / mouth_shift)
//   mouthSmileX      w(corner_raise_x / corner_raise)   mouthFrownX    w(−corner_raise_x / corner_raise)
//   mouthDimpleX     0 (no lip/jaw FAP moves a corner backward)
//   mouthStretchX    w(corner_out_x / corner_widen)
//   mouthRollLower   w(lower_roll_in / lip_roll)        mouthRollUpper w(upper_roll_in / lip_roll)
//   mouthShrugLower  max(w(chin_raise / chin_raise), contact · w(−lower_drop_mid / lower_lip_drop))
//   mouthShrugUpper  contact · w(upper_raise_mid / upper_lip_raise)
//   mouthPressX      w(−gap_x / lip_press)
//   mouthLowerDownX  w(lower_drop_x / lower_lip_drop)
//   mouthUpperUpX    (1 − contact) · w(upper_raise_x / upper_lip_raise)
// (opening, contact, rounding: mouth_shape.h; X = Left or Right, the face's own side.)
#pragma once

#include <array>

#include "avhmm/fap/fap_values.h"
#include "avhmm/fap/mouth_shape.h"

namespace avhmm {

constexpr int kNumArkitBlendshapes = 52;

// Index of each name in arkit_blendshape_names() and BlendshapeWeights.
enum class ArkitBlendshape : int {
  kEyeBlinkLeft, kEyeLookDownLeft, kEyeLookInLeft, kEyeLookOutLeft, kEyeLookUpLeft, kEyeSquintLeft, kEyeWideLeft,
  kEyeBlinkRight, kEyeLookDownRight, kEyeLookInRight, kEyeLookOutRight, kEyeLookUpRight, kEyeSquintRight,
  kEyeWideRight, kJawForward, kJawRight, kJawLeft, kJawOpen, kMouthClose, kMouthFunnel, kMouthPucker, kMouthRight,
  kMouthLeft, kMouthSmileLeft, kMouthSmileRight, kMouthFrownLeft, kMouthFrownRight, kMouthDimpleLeft,
  kMouthDimpleRight, kMouthStretchLeft, kMouthStretchRight, kMouthRollLower, kMouthRollUpper, kMouthShrugLower,
  kMouthShrugUpper, kMouthPressLeft, kMouthPressRight, kMouthLowerDownLeft, kMouthLowerDownRight, kMouthUpperUpLeft,
  kMouthUpperUpRight, kBrowDownLeft, kBrowDownRight, kBrowInnerUp, kBrowOuterUpLeft, kBrowOuterUpRight, kCheekPuff,
  kCheekSquintLeft, kCheekSquintRight, kNoseSneerLeft, kNoseSneerRight, kTongueOut,
};

using BlendshapeWeights = std::array<double, kNumArkitBlendshapes>;

// The ARKit names (ARFaceAnchor.BlendShapeLocation raw values: "jawOpen", …) in the order of
// Live Link Face's recordings (its CSV columns after Timecode and BlendShapeCount are these
// with a capital first letter, then head and eye angles). Apple's documentation groups them
// by region instead; Unreal's EARFaceBlendShape enum has jawLeft/Right and mouthLeft/Right
// the other way round.
const std::array<const char*, kNumArkitBlendshapes>& arkit_blendshape_names();

BlendshapeWeights faps_to_blendshapes(const FapValues& faps, const MouthScales& scales = {});

inline double blendshape(const BlendshapeWeights& w, ArkitBlendshape b) { return w[static_cast<int>(b)]; }

}  // namespace avhmm
