// Facial animation parameter units (FAPU): distances measured on the neutral face, in
// which FAP values are expressed (ISO/IEC 14496-2 Annex C; docs/blendshapes.md):
//   IRISD0 = 3.1.y − 3.3.y    ES0 = 3.5.x − 3.6.x    ENS0 = 3.5.y − 9.15.y
//   MNS0   = 9.15.y − 2.2.y   MW0 = 8.3.x − 8.4.x    (unit = distance / 1024; AU = 1e-5 rad)
// Positions are in the MPEG-4 face frame (+x the face's left, +y up, +z toward the viewer)
// and in the corpus's length unit (pixels, mm, …), so FAP values are unit-free.
//
// The jaw and lip FAPs need only MNS0 and MW0. A mouth-only corpus often lacks the nose
// base 9.15 (GRID's mouth subset has the nose tip, not 9.15), so MNS0 can fall back to a
// stated anthropometric ratio of MW0, and a corpus with one lip corner (EMA) can mirror it
// about the lip midline; the Fapu records where each value came from so the mapping,
// the CLI and the model file can flag it.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_table.h"

namespace avhmm {

enum class FapuSource {
  kMissing,        // cannot be measured on this corpus (NaN)
  kMeasured,       // from the feature points of its definition
  kGiven,          // set by the caller (FapuOptions::mns0 / mw0)
  kMouthWidthRatio,  // MNS0 = FapuOptions::mns0_per_mw0 × MW0 (no 9.15 or no 2.2)
  kMirroredCorner,   // MW0 = 2 |corner.x − midline.x| (only one outer lip corner)
};

struct Fapu {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // The neutral-face distances ("FAPU0"), in the corpus's length unit; NaN when missing.
  double irisd0 = kNaN, es0 = kNaN, ens0 = kNaN, mns0 = kNaN, mw0 = kNaN;
  FapuSource irisd0_source = FapuSource::kMissing, es0_source = FapuSource::kMissing,
             ens0_source = FapuSource::kMissing, mns0_source = FapuSource::kMissing,
             mw0_source = FapuSource::kMissing;

  // One FAP unit of `unit` in corpus length units: distance / 1024 (AU: 1e-5, radians).
  // NaN when the distance is missing.
  double unit(FapUnit unit) const;
  FapuSource source(FapUnit unit) const;
};

struct FapuOptions {
  // MNS0 / MW0 used when MNS0 cannot be measured. Adult norms (Farkas 1994, approx.):
  // subnasale–stomion ≈ 22 mm (men) / 20 mm (women), cheilion–cheilion ≈ 54 / 50 mm,
  // both ≈ 0.40. Set ≤ 0 to make a missing MNS0 an error instead.
  double mns0_per_mw0 = 0.40;
  // Mirror a single outer lip corner about the lip midline (8.1, 8.2, 2.2 or 2.3, the
  // first present) when MW0 cannot be measured from both corners.
  bool mirror_single_corner = true;
  // > 0: use this value (corpus length unit) instead of measuring.
  double mns0 = 0, mw0 = 0;
};

// Measures the FAPUs from neutral feature points `names` [F] at `positions` [F, 3]
// (MPEG-4 frame; NaN entries for axes the corpus lacks). Fails when MW0 (and so MNS0)
// cannot be obtained, or a measured distance is not positive (e.g. swapped corners or a
// flipped axis), naming the feature points involved.
Result<Fapu> measure_fapu(const std::vector<std::string>& names, const Eigen::Ref<const Eigen::MatrixXd>& positions,
                          const FapuOptions& options = {});

// "measured", "given", "mns0_per_mw0", …: for messages, the CLI and the model file.
const char* fapu_source_name(FapuSource source);

}  // namespace avhmm
