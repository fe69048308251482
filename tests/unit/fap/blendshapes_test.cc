// FAPs → ARKit blendshapes and Oculus visemes: hand-computed cases from the formulas in
// blendshapes.h / mouth_shape.h, monotonicity in the shape each name stands for, [0, 1] on
// random FAPs, and the name lists against ARKit's and OVRLipSync's.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/visemes.h"

namespace avhmm {
namespace {

double weight(const FapValues& faps, const std::string& name) {
  const auto& names = arkit_blendshape_names();
  const auto it = std::find_if(names.begin(), names.end(), [&](const char* n) { return name == n; });
  EXPECT_NE(it, names.end()) << name;
  return faps_to_blendshapes(faps)[it - names.begin()];
}

double viseme(const FapValues& faps, Viseme v) { return faps_to_visemes(faps)[static_cast<int>(v)]; }

// Every supported FAP present with value 0: the neutral face.
FapValues neutral() {
  FapValues faps;
  for (const FapInfo& fap : supported_faps()) faps.set(fap.id, 0);
  return faps;
}

// The jaw dropped by `jaw` with the lips riding on it (lower-lip FAPs are jaw-relative: 0).
FapValues jaw_open(double jaw) {
  FapValues faps = neutral();
  faps.set(3, jaw);
  return faps;
}

// Both outer and inner corners moved inward by `narrowing` (MW).
FapValues rounded(double narrowing, double jaw) {
  FapValues faps = jaw_open(jaw);
  for (int id : {6, 7, 53, 54}) faps.set(id, -narrowing);
  return faps;
}

TEST(Blendshapes, NamesAreTheArkitFiftyTwoInCanonicalOrder) {
  // ARFaceAnchor.BlendShapeLocation's 52 raw values in the column order of Live Link Face's
  // CSV recordings (Timecode,BlendShapeCount,EyeBlinkLeft,…,TongueOut,HeadYaw,…).
  const std::vector<std::string> expected = {
      "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
      "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
      "eyeSquintRight", "eyeWideRight", "jawForward", "jawRight", "jawLeft", "jawOpen", "mouthClose", "mouthFunnel",
      "mouthPucker", "mouthRight", "mouthLeft", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft",
      "mouthFrownRight", "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
      "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight",
      "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft",
      "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft",
      "cheekSquintRight", "noseSneerLeft", "noseSneerRight", "tongueOut"};
  const auto& names = arkit_blendshape_names();
  ASSERT_EQ(names.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(names[i], expected[i]) << i;
  EXPECT_EQ(std::string(names[static_cast<int>(ArkitBlendshape::kJawOpen)]), "jawOpen");
  EXPECT_EQ(std::string(names[static_cast<int>(ArkitBlendshape::kMouthUpperUpRight)]), "mouthUpperUpRight");
}

TEST(Visemes, NamesAreOvrLipSyncs) {
  const std::vector<std::string> expected = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                             "nn",  "RR", "aa", "E",  "ih", "oh", "ou"};
  const auto& names = viseme_names();
  ASSERT_EQ(names.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(names[i], expected[i]);
  EXPECT_EQ(std::string(names[static_cast<int>(Viseme::kOU)]), "ou");
}

TEST(Blendshapes, NeutralFaceAndNoFapsGiveAllZero) {
  for (const FapValues& faps : {neutral(), FapValues{}}) {
    const BlendshapeWeights w = faps_to_blendshapes(faps);
    for (int i = 0; i < kNumArkitBlendshapes; ++i) EXPECT_EQ(w[i], 0.0) << arkit_blendshape_names()[i];
  }
}

TEST(Blendshapes, JawOpenIsOpenJawOverItsSaturation) {
  // open_jaw 150 FAPU with the default 300 FAPU saturation: 150 / 300.
  EXPECT_DOUBLE_EQ(weight(jaw_open(150), "jawOpen"), 0.5);
  EXPECT_DOUBLE_EQ(weight(jaw_open(75), "jawOpen"), 0.25);
  EXPECT_DOUBLE_EQ(weight(jaw_open(600), "jawOpen"), 1.0);  // clamped
  EXPECT_DOUBLE_EQ(weight(jaw_open(-40), "jawOpen"), 0.0);  // above the neutral jaw
  // The lips ride on the jaw, so they part with it: no mouthClose, no press; the corners,
  // not raised, sit 0.4 · 150 = 60 FAPU above where the jaw would carry them: smile 60/200.
  EXPECT_DOUBLE_EQ(weight(jaw_open(150), "mouthClose"), 0.0);
  EXPECT_DOUBLE_EQ(weight(jaw_open(150), "mouthPressLeft"), 0.0);
  EXPECT_DOUBLE_EQ(weight(jaw_open(150), "mouthSmileLeft"), 0.3);
  // A custom saturation.
  MouthScales scales;
  scales.jaw_open_fapu = 1080;
  EXPECT_DOUBLE_EQ(blendshape(faps_to_blendshapes(jaw_open(540), scales), ArkitBlendshape::kJawOpen), 0.5);
}

TEST(Blendshapes, HandComputedLipShapes) {
  // Jaw 120, upper lip (inner 4, outer 51) down 60, lower lip (5, 52) up 60 on the jaw: the
  // lips met again. gap = 120 − 60 − 60 = 0; mouthClose = min(jawOpen 0.4, (120 − 0)/300).
  FapValues sealed = jaw_open(120);
  for (int id : {4, 51}) sealed.set(id, 60);
  for (int id : {5, 52}) sealed.set(id, 60);
  EXPECT_DOUBLE_EQ(weight(sealed, "mouthClose"), 0.4);
  // Lower lip up 60 while touching (contact 1): shrug 60 / 120.
  EXPECT_DOUBLE_EQ(weight(sealed, "mouthShrugLower"), 0.5);
  // Lower lip 57 (left of middle) down 40 on the jaw, 52 down 20: side mean 30 → 30 / 120.
  FapValues drop = jaw_open(100);
  drop.set(52, -20);
  drop.set(57, -40);
  EXPECT_DOUBLE_EQ(weight(drop, "mouthLowerDownLeft"), 0.25);
  EXPECT_DOUBLE_EQ(weight(drop, "mouthLowerDownRight"), 10.0 / 120);
  // Left outer corner out by 10 MW: stretch 10 / 20, mouth shifted left by 5: 5 / 250.
  FapValues stretch = neutral();
  stretch.set(53, 10);
  EXPECT_DOUBLE_EQ(weight(stretch, "mouthStretchLeft"), 0.5);
  EXPECT_DOUBLE_EQ(weight(stretch, "mouthStretchRight"), 0.0);
  EXPECT_DOUBLE_EQ(weight(stretch, "mouthLeft"), 5.0 / 250);
  EXPECT_DOUBLE_EQ(weight(stretch, "mouthRight"), 0.0);
  // Jaw shifted to the face's right by 50 MW: jawRight 50 / 200.
  FapValues shift = neutral();
  shift.set(15, 50);
  EXPECT_DOUBLE_EQ(weight(shift, "jawRight"), 0.25);
  EXPECT_DOUBLE_EQ(weight(shift, "jawLeft"), 0.0);
  // Inner lips pressed 30 FAPU beyond the neutral contour on the left (8 down 15, 10 up 15).
  FapValues press = neutral();
  press.set(8, 15);
  press.set(10, 15);
  EXPECT_DOUBLE_EQ(weight(press, "mouthPressLeft"), 0.3);
  EXPECT_DOUBLE_EQ(weight(press, "mouthPressRight"), 0.0);
}

TEST(Blendshapes, MoreOpeningGivesMoreJawOpen) {
  double previous = -1;
  for (double jaw = 0; jaw <= 400; jaw += 10) {
    const double w = weight(jaw_open(jaw), "jawOpen");
    EXPECT_GE(w, previous) << jaw;
    if (jaw <= 300) EXPECT_GT(w, previous) << jaw;  // strictly, up to the saturation
    previous = w;
  }
}

TEST(Blendshapes, MoreRoundingGivesMorePuckerOrFunnel) {
  for (double jaw : {0.0, 100.0, 250.0}) {
    double previous = -1;
    for (double narrowing = 0; narrowing <= 16; narrowing += 2) {
      const FapValues faps = rounded(narrowing, jaw);
      const double sum = weight(faps, "mouthPucker") + weight(faps, "mouthFunnel");
      EXPECT_GT(sum, previous) << "narrowing " << narrowing << " jaw " << jaw;
      previous = sum;
    }
  }
  // Protrusion (3-D FAPs 16, 17) rounds the lips too.
  FapValues forward = neutral();
  forward.set(16, 150);
  forward.set(17, 150);
  EXPECT_DOUBLE_EQ(weight(forward, "mouthPucker"), 0.5);
  // Nearly closed rounded lips pucker; wide open ones funnel.
  EXPECT_GT(weight(rounded(12, 0), "mouthPucker"), weight(rounded(12, 0), "mouthFunnel"));
  EXPECT_GT(weight(rounded(12, 300), "mouthFunnel"), weight(rounded(12, 300), "mouthPucker"));
}

TEST(Blendshapes, PressedLipsGiveMouthPressAndThePPViseme) {
  double previous = -1;
  for (double squeeze = 0; squeeze <= 50; squeeze += 5) {
    FapValues faps = neutral();
    for (int id : {4, 8, 9}) faps.set(id, squeeze);  // upper lip down
    for (int id : {5, 10, 11}) faps.set(id, squeeze);  // lower lip up
    const double press = weight(faps, "mouthPressLeft");
    EXPECT_GT(press, previous);
    previous = press;
    if (squeeze >= 30) EXPECT_GT(viseme(faps, Viseme::kPP), viseme(faps, Viseme::kSil)) << squeeze;
  }
  // Lips sealed against an open jaw: mouthClose grows with the jaw they are sealed against.
  double close_previous = -1;
  for (double jaw = 20; jaw <= 200; jaw += 20) {
    FapValues faps = jaw_open(jaw);
    faps.set(5, jaw);  // the lower lip rises on the jaw back to the upper lip
    const double close = weight(faps, "mouthClose");
    EXPECT_GT(close, close_previous);
    EXPECT_LE(close, weight(faps, "jawOpen"));
    close_previous = close;
  }
}

TEST(Visemes, FollowTheMouthShape) {
  // Neutral: sil is the nearest prototype.
  const VisemeWeights rest = faps_to_visemes(neutral());
  EXPECT_EQ(std::max_element(rest.begin(), rest.end()) - rest.begin(), static_cast<int>(Viseme::kSil));
  // A wide open jaw (gap 0.9 · 430) is aa; rounded and nearly closed is ou; open and rounded oh.
  const VisemeWeights open = faps_to_visemes(jaw_open(0.9 * 430));
  EXPECT_EQ(std::max_element(open.begin(), open.end()) - open.begin(), static_cast<int>(Viseme::kAA));
  const VisemeWeights ou = faps_to_visemes(rounded(16, 86));
  EXPECT_EQ(std::max_element(ou.begin(), ou.end()) - ou.begin(), static_cast<int>(Viseme::kOU));
  const VisemeWeights oh = faps_to_visemes(rounded(11, 280));
  EXPECT_EQ(std::max_element(oh.begin(), oh.end()) - oh.begin(), static_cast<int>(Viseme::kOH));
  // aa grows with the opening.
  double previous = -1;
  for (double jaw = 0; jaw <= 380; jaw += 20) {
    const double aa = viseme(jaw_open(jaw), Viseme::kAA);
    EXPECT_GT(aa, previous) << jaw;
    previous = aa;
  }
  // σ ≤ 0: one-hot.
  VisemeOptions hard;
  hard.sigma = 0;
  const VisemeWeights one_hot = faps_to_visemes(jaw_open(0.9 * 430), hard);
  EXPECT_EQ(one_hot[static_cast<int>(Viseme::kAA)], 1.0);
  EXPECT_EQ(std::accumulate(one_hot.begin(), one_hot.end(), 0.0), 1.0);
}

TEST(Blendshapes, WeightsStayInUnitRangeOnRandomFaps) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    FapValues faps;
    for (const FapInfo& fap : supported_faps()) {
      if (rng() % 5 == 0) continue;  // some absent
      // Within the standard's range, and sometimes far beyond it (lenient readers).
      const double scale = rng() % 10 == 0 ? 10.0 : 1.0;
      std::uniform_real_distribution<double> value(scale * fap.min_value, scale * fap.max_value);
      faps.set(fap.id, value(rng));
    }
    const BlendshapeWeights w = faps_to_blendshapes(faps);
    for (int i = 0; i < kNumArkitBlendshapes; ++i) {
      EXPECT_GE(w[i], 0.0) << arkit_blendshape_names()[i];
      EXPECT_LE(w[i], 1.0) << arkit_blendshape_names()[i];
    }
    for (int i = 0; i < static_cast<int>(ArkitBlendshape::kJawForward); ++i) EXPECT_EQ(w[i], 0.0);  // eyes
    for (int i = static_cast<int>(ArkitBlendshape::kBrowDownLeft); i < kNumArkitBlendshapes; ++i) EXPECT_EQ(w[i], 0.0);
    const VisemeWeights v = faps_to_visemes(faps);
    double sum = 0;
    for (double x : v) {
      EXPECT_GE(x, 0.0);
      EXPECT_LE(x, 1.0);
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace avhmm
