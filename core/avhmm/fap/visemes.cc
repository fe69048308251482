// FAPs → Oculus viseme weights (the formula is in visemes.h).
#include "avhmm/fap/visemes.h"

#include <algorithm>
#include <cmath>

namespace avhmm {
namespace {

struct Prototype {
  double opening, spread, rounding, press;
};

// Typical lip posture of each viseme in the coordinates of visemes.h, read from the usual
// viseme charts (OVRLipSync's reference images, Preston Blair's mouth set): the opening
// from lips pressed (PP) to the widest vowel (aa); spread for the front vowels and
// sibilants; rounding for the back rounded vowels and postalveolars.
constexpr std::array<Prototype, kNumVisemes> kPrototypes = {{
    {0.0, 0.0, 0.0, 0.0},    // sil: lips closed, relaxed
    {0.0, 0.0, 0.0, 0.6},    // PP: p b m, lips pressed
    {0.12, 0.2, 0.0, 0.0},   // FF: f v, lower lip under the upper teeth, nearly closed
    {0.25, 0.25, 0.0, 0.0},  // TH: tongue between the teeth, slightly open
    {0.3, 0.35, 0.0, 0.0},   // DD: t d, slightly open
    {0.4, 0.25, 0.0, 0.0},   // kk: k g, open, neutral lips
    {0.25, 0.0, 0.6, 0.0},   // CH: ch j sh, lips rounded forward
    {0.15, 0.6, 0.0, 0.0},   // SS: s z, teeth together, lips spread
    {0.2, 0.3, 0.0, 0.0},    // nn: n l, slightly open
    {0.3, 0.1, 0.4, 0.0},    // RR: r, lips a little rounded
    {0.9, 0.4, 0.0, 0.0},    // aa: widest open
    {0.5, 0.7, 0.0, 0.0},    // E: half open, spread
    {0.3, 0.8, 0.0, 0.0},    // ih: slightly open, most spread
    {0.65, 0.0, 0.7, 0.0},   // oh: open and rounded
    {0.2, 0.0, 1.0, 0.0},    // ou: nearly closed, most rounded
}};

}  // namespace

const std::array<const char*, kNumVisemes>& viseme_names() {
  static const std::array<const char*, kNumVisemes> kNames = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                                              "nn",  "RR", "aa", "E",  "ih", "oh", "ou"};
  return kNames;
}

VisemeWeights faps_to_visemes(const FapValues& faps, const VisemeOptions& options) {
  const MouthScales& k = options.scales;
  const MouthShape s = measure_mouth_shape(faps, k);
  const Prototype x = {mouth_opening(s, k), mouth_spread(s, k), mouth_rounding(s, k), mouth_press(s, k)};
  // Distances are measured from the nearest prototype, so the largest exponent is 0 and the
  // sum is ≥ 1: no underflow to 0/0 however far x is (all coordinates are in [0, 1] anyway).
  std::array<double, kNumVisemes> d2{};
  double nearest = INFINITY;
  for (int v = 0; v < kNumVisemes; ++v) {
    const Prototype& p = kPrototypes[v];
    const double a = x.opening - p.opening, b = x.spread - p.spread, c = x.rounding - p.rounding,
                 e = x.press - p.press;
    d2[v] = a * a + b * b + c * c + e * e;
    nearest = std::min(nearest, d2[v]);
  }
  VisemeWeights w{};
  if (!(options.sigma > 0)) {  // σ ≤ 0: the nearest prototype alone
    w[std::min_element(d2.begin(), d2.end()) - d2.begin()] = 1;
    return w;
  }
  double sum = 0;
  const double inv_two_var = 1.0 / (2 * options.sigma * options.sigma);
  for (int v = 0; v < kNumVisemes; ++v) sum += (w[v] = std::exp(-(d2[v] - nearest) * inv_two_var));
  for (double& weight : w) weight /= sum;
  return w;
}

}  // namespace avhmm
