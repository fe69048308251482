// The articulatory model behind `avhmm corpus synth` (docs/articulatory_model.md): per-phone
// targets for jaw opening, lip aperture, spreading/rounding and protrusion, blended over
// time by Cohen & Massaro's (1993) dominance functions, then drawn as 2-D marks around the
// mouth of a speaker-specific face.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/random.h"
#include "avhmm/corpus/espeak_synth.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm::corpus {

// The four articulatory parameters, in this column order.
enum ArticulatoryParameter { kJaw = 0, kAperture = 1, kSpread = 2, kProtrusion = 3, kNumParameters = 4 };

struct PhoneTarget {
  const char* phones;  // space-separated espeak-ng mnemonics of this class
  double target[kNumParameters];     // jaw mm, aperture mm, spread (−1 round … +1 spread), protrusion mm
  double dominance[kNumParameters];  // α: how strongly the phone imposes each target
  double theta_before, theta_after;  // 1/s: decay of the dominance before/after the centre
};

// The class of an espeak-ng phoneme ("_" pauses and unknown phones: see the .cc); never null.
const PhoneTarget& phone_target(const std::string& phone);

// Parameter tracks [T, 4] at `times_s` (seconds): F_p(t) = Σ_s D_sp(t) T_sp / Σ_s D_sp(t),
// D_sp(t) = α_sp exp(−θ_s |t − c_s|) with θ_s = theta_before for t < c_s, theta_after after.
// Diphthongs are split into their two vowels; pauses into ≤ 0.1 s pieces so that a long
// silence keeps its hold on the mouth.
Eigen::MatrixXd articulate(const std::vector<PhoneSegment>& phones, const std::vector<double>& times_s);

// One synthetic speaker's face (mm, image axes: x to the image right = subject's left, y down,
// origin at the nose tip).
struct FaceGeometry {
  double mouth_half_width = 25, mouth_y = 22, upper_lip = 8, lower_lip = 10, chin_y = 64;
  double nostril_half_width = 16, nose_bridge_y = -30;
  double jaw_gain = 1, aperture_gain = 1, spread_gain = 1;
};
FaceGeometry random_geometry(Random& random);

// The marks the synthetic corpus draws (names as docs/corpus.md, MPEG-4 FPs beside them).
MarkLayout synth_layout();
std::vector<std::pair<std::string, std::string>> synth_feature_points();
std::vector<std::string> synth_reference_marks();

// Marks of one frame [P·2] (coordinate-major) for parameters p [4], before head motion.
Eigen::VectorXd render_face(const FaceGeometry& face, const Eigen::Ref<const Eigen::VectorXd>& parameters);

}  // namespace avhmm::corpus
