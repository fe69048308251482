// The MPEG-4 facial animation parameters (FAPs) avhmm supports: the jaw and lip FAPs 3–18
// (inner lip contour, jaw) and 51–60 (outer lip contour), ISO/IEC 14496-2 Annex C.
//
// Each FAP moves one feature point (FP) along one axis of the MPEG-4 face frame
// (+x = the face's own left, +y = up, +z = toward the viewer) by value × FAPU, where the
// FAPU is a distance on the neutral face / 1024 (see fapu.h). "Unidirectional" FAPs only
// take non-negative values. Ranges are the standard's I-frame ranges as reported by open
// MPEG-4 players (Xface, visage headers); unverified against the standard's own table.
#pragma once

#include <array>
#include <string>

namespace avhmm {

// Number of FAP slots in a .fap mask (FAP ids 1..68).
constexpr int kNumFaps = 68;

// The FAP ids avhmm computes and renders; the value is the standard's FAP number.
enum class FapId : int {
  kOpenJaw = 3,               // jaw down (FP 2.1, MNS, ≥ 0); moves the whole lower face
  kLowerTMidlip = 4,          // inner upper-lip middle down (FP 2.2, MNS)
  kRaiseBMidlip = 5,          // inner lower-lip middle up (FP 2.3, MNS)
  kStretchLCornerlip = 6,     // inner left lip corner toward the face's left (FP 2.4, MW)
  kStretchRCornerlip = 7,     // inner right lip corner toward the face's right (FP 2.5, MW)
  kLowerTLipLm = 8,           // inner upper lip, left of middle, down (FP 2.6, MNS)
  kLowerTLipRm = 9,           // inner upper lip, right of middle, down (FP 2.7, MNS)
  kRaiseBLipLm = 10,          // inner lower lip, left of middle, up (FP 2.8, MNS)
  kRaiseBLipRm = 11,          // inner lower lip, right of middle, up (FP 2.9, MNS)
  kRaiseLCornerlip = 12,      // inner left lip corner up (FP 2.4, MNS)
  kRaiseRCornerlip = 13,      // inner right lip corner up (FP 2.5, MNS)
  kThrustJaw = 14,            // jaw forward (FP 2.1, MNS, ≥ 0; needs 3-D marks)
  kShiftJaw = 15,             // jaw sideways toward the face's right (FP 2.1, MW)
  kPushBLip = 16,             // lower lip forward (FP 2.3, MNS; needs 3-D marks)
  kPushTLip = 17,             // upper lip forward (FP 2.2, MNS; needs 3-D marks)
  kDepressChin = 18,          // chin boss up (FP 2.10, MNS)
  kLowerTMidlipO = 51,        // outer upper-lip middle down (FP 8.1, MNS)
  kRaiseBMidlipO = 52,        // outer lower-lip middle up (FP 8.2, MNS)
  kStretchLCornerlipO = 53,   // outer left lip corner toward the face's left (FP 8.3, MW)
  kStretchRCornerlipO = 54,   // outer right lip corner toward the face's right (FP 8.4, MW)
  kLowerTLipLmO = 55,         // outer upper lip, left of middle, down (FP 8.5, MNS)
  kLowerTLipRmO = 56,         // outer upper lip, right of middle, down (FP 8.6, MNS)
  kRaiseBLipLmO = 57,         // outer lower lip, left of middle, up (FP 8.7, MNS)
  kRaiseBLipRmO = 58,         // outer lower lip, right of middle, up (FP 8.8, MNS)
  kRaiseLCornerlipO = 59,     // outer left lip corner up (FP 8.3, MNS)
  kRaiseRCornerlipO = 60,     // outer right lip corner up (FP 8.4, MNS)
};

// The face's measured distances that FAP values are expressed in (fapu.h).
enum class FapUnit {
  kMns,    // mouth–nose separation MNS0 / 1024
  kMw,     // mouth width MW0 / 1024
  kEs,     // eye separation ES0 / 1024 (not used by the supported FAPs)
  kEns,    // eye–nose separation ENS0 / 1024 (not used by the supported FAPs)
  kIrisd,  // iris diameter IRISD0 / 1024 (not used by the supported FAPs)
  kAu,     // angle unit, 1e-5 rad (not used by the supported FAPs)
};

struct FapInfo {
  int id = 0;                       // FAP number, 1..68
  const char* name = "";            // the standard's name, e.g. "open_jaw"
  FapUnit unit = FapUnit::kMns;
  bool bidirectional = true;        // false: values ≥ 0 only
  int axis = 1;                     // 0 = x, 1 = y, 2 = z of the MPEG-4 face frame
  int sign = 1;                     // +1 when a positive value moves the FP along +axis
  const char* feature_point = "";   // e.g. "2.1"
  bool jaw_relative = false;        // measured relative to the jaw (see compute_faps)
  int min_value = 0;                // the standard's range (I-frame), in FAPU
  int max_value = 0;
};

// The supported FAPs in increasing id order (26 entries).
const std::array<FapInfo, 26>& supported_faps();

// The table entry of FAP `id`, or nullptr when `id` is not a supported FAP.
const FapInfo* find_fap(int id);

// The FAP's direction in the MPEG-4 frame as a unit vector (x, y, z).
std::array<double, 3> fap_direction(const FapInfo& fap);

// "MNS", "MW", …: for messages and the CLI.
const char* fap_unit_name(FapUnit unit);

}  // namespace avhmm
