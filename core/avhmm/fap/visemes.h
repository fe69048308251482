// FAPs → the 15 Oculus (OVRLipSync) viseme weights, sil PP FF TH DD kk CH SS nn RR aa E ih oh
// ou, the morph targets of Ready Player Me and other avatars ("viseme_aa", …). Made from the
// same mouth shape as the blendshapes (mouth_shape.h), summarised as four numbers in [0, 1]:
//   x = (opening, spread, rounding, press)
// Each viseme has a prototype mouth shape p_v (its typical lip posture; visemes.cc lists
// them), and its weight is a normalised Gaussian similarity
//   w_v = exp(−|x − p_v|² / 2σ²) / Σ_u exp(−|x − p_u|² / 2σ²)
// so the weights are in [0, 1] and sum to 1, as OVRLipSync's do. The lips alone cannot tell
// tongue visemes apart (DD, kk, nn, TH, SS differ inside the mouth): they get the share
// their lip posture earns, so expect them blended; sil and PP differ only by press (lips
// relaxed vs pressed).
#pragma once

#include <array>

#include "avhmm/fap/fap_values.h"
#include "avhmm/fap/mouth_shape.h"

namespace avhmm {

constexpr int kNumVisemes = 15;

enum class Viseme : int { kSil, kPP, kFF, kTH, kDD, kKK, kCH, kSS, kNN, kRR, kAA, kE, kIH, kOH, kOU };

using VisemeWeights = std::array<double, kNumVisemes>;

// "sil", "PP", … "ou" in OVRLipSync's order (its Viseme enum).
const std::array<const char*, kNumVisemes>& viseme_names();

struct VisemeOptions {
  MouthScales scales;  // the blendshapes' saturation points
  // σ of the similarity, in units of the [0, 1] coordinates: 0.2 lets one frame belong
  // mostly to the nearest prototype and partly to its neighbours (prototypes sit 0.1–0.4
  // apart). Smaller: sharper, more jumpy; larger: everything blends. ≤ 0: the nearest
  // prototype alone gets 1.
  double sigma = 0.2;
};

VisemeWeights faps_to_visemes(const FapValues& faps, const VisemeOptions& options = {});

}  // namespace avhmm
