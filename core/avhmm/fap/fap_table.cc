// The supported FAPs' table (Annex C of ISO/IEC 14496-2 as documented by open players).
#include "avhmm/fap/fap_table.h"

namespace avhmm {
namespace {

constexpr int kX = 0, kY = 1, kZ = 2;
constexpr bool kU = false, kB = true;  // unidirectional / bidirectional
constexpr bool kJaw = true;            // jaw-relative FP (lower lip and chin)

// id, name, unit, U/B, axis, sign, FP, jaw-relative, min, max.
// Directions: down = −y, up = +y, left (the face's own) = +x, right = −x, forward = +z.
constexpr std::array<FapInfo, 26> kFaps = {{
    {3, "open_jaw", FapUnit::kMns, kU, kY, -1, "2.1", false, 0, 1080},
    {4, "lower_t_midlip", FapUnit::kMns, kB, kY, -1, "2.2", false, -600, 600},
    {5, "raise_b_midlip", FapUnit::kMns, kB, kY, +1, "2.3", kJaw, -1860, 1860},
    {6, "stretch_l_cornerlip", FapUnit::kMw, kB, kX, +1, "2.4", false, -600, 600},
    {7, "stretch_r_cornerlip", FapUnit::kMw, kB, kX, -1, "2.5", false, -600, 600},
    {8, "lower_t_lip_lm", FapUnit::kMns, kB, kY, -1, "2.6", false, -600, 600},
    {9, "lower_t_lip_rm", FapUnit::kMns, kB, kY, -1, "2.7", false, -600, 600},
    {10, "raise_b_lip_lm", FapUnit::kMns, kB, kY, +1, "2.8", kJaw, -1860, 1860},
    {11, "raise_b_lip_rm", FapUnit::kMns, kB, kY, +1, "2.9", kJaw, -1860, 1860},
    {12, "raise_l_cornerlip", FapUnit::kMns, kB, kY, +1, "2.4", false, -600, 600},
    {13, "raise_r_cornerlip", FapUnit::kMns, kB, kY, +1, "2.5", false, -600, 600},
    {14, "thrust_jaw", FapUnit::kMns, kU, kZ, +1, "2.1", false, 0, 600},
    {15, "shift_jaw", FapUnit::kMw, kB, kX, -1, "2.1", false, -1080, 1080},
    {16, "push_b_lip", FapUnit::kMns, kB, kZ, +1, "2.3", kJaw, -1080, 1080},
    {17, "push_t_lip", FapUnit::kMns, kB, kZ, +1, "2.2", false, -1080, 1080},
    {18, "depress_chin", FapUnit::kMns, kB, kY, +1, "2.10", kJaw, -420, 420},
    {51, "lower_t_midlip_o", FapUnit::kMns, kB, kY, -1, "8.1", false, -600, 600},
    {52, "raise_b_midlip_o", FapUnit::kMns, kB, kY, +1, "8.2", kJaw, -1860, 1860},
    {53, "stretch_l_cornerlip_o", FapUnit::kMw, kB, kX, +1, "8.3", false, -600, 600},
    {54, "stretch_r_cornerlip_o", FapUnit::kMw, kB, kX, -1, "8.4", false, -600, 600},
    {55, "lower_t_lip_lm_o", FapUnit::kMns, kB, kY, -1, "8.5", false, -600, 600},
    {56, "lower_t_lip_rm_o", FapUnit::kMns, kB, kY, -1, "8.6", false, -600, 600},
    {57, "raise_b_lip_lm_o", FapUnit::kMns, kB, kY, +1, "8.7", kJaw, -1860, 1860},
    {58, "raise_b_lip_rm_o", FapUnit::kMns, kB, kY, +1, "8.8", kJaw, -1860, 1860},
    {59, "raise_l_cornerlip_o", FapUnit::kMns, kB, kY, +1, "8.3", false, -600, 600},
    {60, "raise_r_cornerlip_o", FapUnit::kMns, kB, kY, +1, "8.4", false, -600, 600},
}};

}  // namespace

const std::array<FapInfo, 26>& supported_faps() { return kFaps; }

const FapInfo* find_fap(int id) {
  for (const FapInfo& fap : kFaps) {
    if (fap.id == id) return &fap;
  }
  return nullptr;
}

std::array<double, 3> fap_direction(const FapInfo& fap) {
  std::array<double, 3> direction = {0, 0, 0};
  direction[fap.axis] = fap.sign;
  return direction;
}

const char* fap_unit_name(FapUnit unit) {
  switch (unit) {
    case FapUnit::kMns: return "MNS";
    case FapUnit::kMw: return "MW";
    case FapUnit::kEs: return "ES";
    case FapUnit::kEns: return "ENS";
    case FapUnit::kIrisd: return "IRISD";
    case FapUnit::kAu: return "AU";
  }
  return "?";
}

}  // namespace avhmm
