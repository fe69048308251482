#include "avhmm/training/ibug68_layout.h"

namespace avhmm {

const Ibug68Mark kIbug68Marks[kIbug68MarkCount] = {
    {48, "lip_corner_right", "8.4"},      {49, "upper_lip_outer_right", "8.6"},
    {50, "upper_lip_peak_right", "8.9"},  {51, "upper_lip_outer_mid", "8.1"},
    {52, "upper_lip_peak_left", "8.10"},  {53, "upper_lip_outer_left", "8.5"},
    {54, "lip_corner_left", "8.3"},       {55, "lower_lip_outer_left", "8.7"},
    {56, "lower_lip_outer_left_mid", ""}, {57, "lower_lip_outer_mid", "8.2"},
    {58, "lower_lip_outer_right_mid", ""}, {59, "lower_lip_outer_right", "8.8"},
    {60, "inner_lip_corner_right", "2.5"}, {61, "upper_lip_inner_right", "2.7"},
    {62, "upper_lip_inner_mid", "2.2"},   {63, "upper_lip_inner_left", "2.6"},
    {64, "inner_lip_corner_left", "2.4"}, {65, "lower_lip_inner_left", "2.8"},
    {66, "lower_lip_inner_mid", "2.3"},   {67, "lower_lip_inner_right", "2.9"},
    {8, "chin", "2.1"},
    {27, "nose_bridge", ""},              {28, "nose_ridge_upper", ""},
    {29, "nose_ridge_lower", ""},         {30, "nose_tip", "9.3"},
    {31, "nostril_right", ""},            {32, "nose_base_right", ""},
    {33, "subnasale", "9.15"},            {34, "nose_base_left", ""},
    {35, "nostril_left", ""},
};

namespace {

// Nose points that do not move with speech: bridge, ridge, tip and the nostril wings
// (33 and its neighbours follow the upper lip a little, so they are not references).
constexpr const char* kReferences[] = {"nose_bridge", "nose_ridge_upper", "nose_ridge_lower", "nose_tip",
                                       "nostril_right", "nostril_left"};

}  // namespace

CorpusLayout ibug68_layout(double frame_rate_hz) {
  CorpusLayout layout;
  layout.frame_rate_hz = frame_rate_hz;
  layout.units = "px";
  layout.marks.dim = 2;
  for (const Ibug68Mark& m : kIbug68Marks) {
    layout.marks.names.push_back(m.name);
    if (*m.feature_point) layout.feature_points[m.name] = m.feature_point;
  }
  for (const char* r : kReferences) layout.reference_marks.push_back(r);
  layout.head_motion = HeadMotion::kSimilarity;
  layout.neutral.method = NeutralMethod::kUtteranceFrames;
  return layout;
}

}  // namespace avhmm
