#include "avhmm/corpus/articulatory_model.h"

#include <cmath>
#include <sstream>

namespace avhmm::corpus {

namespace {

// Targets and dominances (docs/articulatory_model.md has the reasoning). Vowels set the jaw
// and the lips; bilabials close the lips (high aperture dominance, fast decay); coronal and
// velar consonants barely constrain the lips, so the neighbouring vowels' rounding spreads
// over them (anticipatory co-articulation, e.g. the rounding of "u" across "n" in "uno").
//                       phones                      J    A    S     R      αJ   αA   αS   αR    θb  θa
constexpr PhoneTarget kTargets[] = {
    {"_ _: _!",                              {0.0, 0.0, 0.0, 0.0}, {0.6, 0.6, 0.3, 0.3}, 14, 14},
    {"a a# a:",                             {12., 9.0, 0.2, 0.0}, {1.0, 1.0, 0.6, 0.6}, 12, 16},
    {"e E e:",                              {7.0, 6.0, 0.6, 0.0}, {1.0, 1.0, 0.8, 0.8}, 12, 16},
    {"i i:",                                {4.0, 4.0, 1.0, 0.0}, {1.0, 1.0, 1.0, 1.0}, 12, 16},
    {"o O o:",                              {9.0, 7.0, -0.6, 4.0}, {1.0, 1.0, 1.0, 1.0}, 12, 16},
    {"u u:",                                {4.0, 3.0, -1.0, 6.0}, {1.0, 1.0, 1.2, 1.2}, 12, 16},
    {"j I",                                 {3.0, 3.0, 0.8, 0.0}, {0.6, 0.6, 0.8, 0.8}, 14, 18},
    {"w U",                                 {3.0, 2.0, -0.9, 5.0}, {0.6, 0.6, 1.2, 1.2}, 14, 18},
    {"p b m",                               {2.0, 0.0, 0.0, 0.0}, {0.6, 3.0, 0.3, 0.3}, 25, 25},
    {"B",                                   {2.5, 1.0, 0.0, 0.0}, {0.6, 1.5, 0.3, 0.3}, 20, 20},
    {"f v",                                 {2.0, 1.0, 0.0, 0.0}, {0.6, 2.0, 0.3, 0.3}, 20, 20},
    {"t d D T s z n l r * ** R",            {3.0, 3.0, 0.1, 0.0}, {0.4, 0.3, 0.15, 0.15}, 16, 16},
    {"tS S Z dZ J L y jj n^ l^",            {3.0, 3.0, -0.2, 2.0}, {0.5, 0.4, 0.5, 0.5}, 16, 16},
    {"k g G x N h",                         {4.0, 4.0, 0.0, 0.0}, {0.3, 0.2, 0.1, 0.1}, 16, 16},
};
constexpr int kSilence = 0, kConsonantDefault = 11;

bool in_class(const PhoneTarget& t, const std::string& phone) {
  std::istringstream in(t.phones);
  std::string p;
  while (in >> p)
    if (p == phone) return true;
  return false;
}

// espeak-ng diphthongs → their two vowel targets.
bool split_diphthong(const std::string& phone, std::string* first, std::string* second) {
  static const char* const kDiphthongs[][3] = {{"eI", "e", "j"}, {"aI", "a", "j"}, {"oI", "o", "j"},
                                               {"aU", "a", "w"}, {"eU", "e", "w"}, {"oU", "o", "w"}};
  for (const auto& d : kDiphthongs)
    if (phone == d[0]) {
      *first = d[1];
      *second = d[2];
      return true;
    }
  return false;
}

struct Segment {
  const PhoneTarget* target;
  double centre;
};

}  // namespace

const PhoneTarget& phone_target(const std::string& phone) {
  for (const PhoneTarget& t : kTargets)
    if (in_class(t, phone)) return t;
  // espeak marks stress/length with ' , : ; strip them once before giving up.
  std::string bare;
  for (char c : phone)
    if (c != '\'' && c != ',' && c != ':' && c != ';') bare += c;
  if (bare != phone && !bare.empty()) return phone_target(bare);
  return phone.empty() || phone[0] == '_' ? kTargets[kSilence] : kTargets[kConsonantDefault];
}

Eigen::MatrixXd articulate(const std::vector<PhoneSegment>& phones, const std::vector<double>& times_s) {
  std::vector<Segment> segments;
  for (const PhoneSegment& p : phones) {
    const double duration = p.end_s - p.start_s;
    std::string a, b;
    const PhoneTarget& t = phone_target(p.phone);
    if (split_diphthong(p.phone, &a, &b)) {
      segments.push_back({&phone_target(a), p.start_s + 0.25 * duration});
      segments.push_back({&phone_target(b), p.start_s + 0.75 * duration});
    } else if (&t == &kTargets[kSilence] && duration > 0.1) {
      const int pieces = static_cast<int>(std::ceil(duration / 0.1));
      for (int i = 0; i < pieces; ++i) segments.push_back({&t, p.start_s + (i + 0.5) * duration / pieces});
    } else {
      segments.push_back({&t, p.start_s + 0.5 * duration});
    }
  }
  Eigen::MatrixXd out(times_s.size(), kNumParameters);
  for (size_t i = 0; i < times_s.size(); ++i) {
    const double t = times_s[i];
    for (int p = 0; p < kNumParameters; ++p) {
      double num = 0, den = 0;
      for (const Segment& s : segments) {
        const double tau = t - s.centre;
        const double theta = tau < 0 ? s.target->theta_before : s.target->theta_after;
        const double d = s.target->dominance[p] * std::exp(-theta * std::abs(tau));
        num += d * s.target->target[p];
        den += d;
      }
      out(i, p) = den > 1e-300 ? num / den : 0.0;
    }
  }
  return out;
}

FaceGeometry random_geometry(Random& random) {
  FaceGeometry g;
  g.mouth_half_width = random.uniform(22, 28);
  g.mouth_y = random.uniform(19, 25);
  g.upper_lip = random.uniform(6, 10);
  g.lower_lip = random.uniform(8, 12);
  g.chin_y = g.mouth_y + random.uniform(38, 46);
  g.nostril_half_width = random.uniform(14, 18);
  g.nose_bridge_y = -random.uniform(27, 33);
  g.jaw_gain = random.uniform(0.8, 1.2);
  g.aperture_gain = random.uniform(0.8, 1.2);
  g.spread_gain = random.uniform(0.8, 1.2);
  return g;
}

namespace {
// Mark order of the synthetic corpus; the FP column is MPEG-4's (left/right = subject's).
constexpr const char* kSynthMarks[][2] = {
    {"lip_corner_right", "8.4"},      {"lip_corner_left", "8.3"},      {"upper_lip_outer_mid", "8.1"},
    {"lower_lip_outer_mid", "8.2"},   {"upper_lip_outer_right", "8.6"}, {"upper_lip_outer_left", "8.5"},
    {"lower_lip_outer_right", "8.8"}, {"lower_lip_outer_left", "8.7"}, {"upper_lip_inner_mid", "2.2"},
    {"lower_lip_inner_mid", "2.3"},   {"chin", "2.1"},                 {"nose_bridge", ""},
    {"nose_tip", "9.3"},              {"nostril_right", ""},           {"nostril_left", ""},
};
enum {
  kCornerR, kCornerL, kUpperOuterMid, kLowerOuterMid, kUpperOuterR, kUpperOuterL, kLowerOuterR, kLowerOuterL,
  kUpperInnerMid, kLowerInnerMid, kChin, kNoseBridge, kNoseTip, kNostrilR, kNostrilL, kNumMarks
};
}  // namespace

MarkLayout synth_layout() {
  MarkLayout layout;
  layout.dim = 2;
  for (const auto& m : kSynthMarks) layout.names.push_back(m[0]);
  return layout;
}

std::vector<std::pair<std::string, std::string>> synth_feature_points() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& m : kSynthMarks)
    if (*m[1]) out.emplace_back(m[0], m[1]);
  return out;
}

std::vector<std::string> synth_reference_marks() { return {"nose_bridge", "nose_tip", "nostril_right", "nostril_left"}; }

Eigen::VectorXd render_face(const FaceGeometry& g, const Eigen::Ref<const Eigen::VectorXd>& p) {
  const double jaw = g.jaw_gain * p(kJaw), gap = g.aperture_gain * std::max(p(kAperture), 0.0);
  const double spread = g.spread_gain * p(kSpread), protrusion = p(kProtrusion);
  // Spreading widens the mouth and thins the lips; rounding/protrusion narrows it and
  // everts the lips (taller outer contour).
  const double half_width = g.mouth_half_width * (1 + 0.10 * spread) - 0.6 * protrusion;
  const double thickness = 1 + 0.05 * protrusion - 0.08 * std::max(spread, 0.0);
  const double corner_y = g.mouth_y + 0.25 * jaw;
  const double upper_inner = g.mouth_y - 0.25 * gap, lower_inner = g.mouth_y + 0.75 * gap;
  const double upper_outer = upper_inner - g.upper_lip * thickness;
  const double lower_outer = lower_inner + g.lower_lip * thickness;
  Eigen::VectorXd f(2 * kNumMarks);
  auto set = [&](int mark, double x, double y) {
    f(mark) = x;
    f(kNumMarks + mark) = y;
  };
  set(kCornerR, -half_width, corner_y);
  set(kCornerL, half_width, corner_y);
  set(kUpperOuterMid, 0, upper_outer);
  set(kLowerOuterMid, 0, lower_outer);
  // Quarter points: halfway across, most of the way to the mid-line height.
  set(kUpperOuterR, -0.5 * half_width, corner_y + 0.8 * (upper_outer - corner_y));
  set(kUpperOuterL, 0.5 * half_width, corner_y + 0.8 * (upper_outer - corner_y));
  set(kLowerOuterR, -0.5 * half_width, corner_y + 0.75 * (lower_outer - corner_y));
  set(kLowerOuterL, 0.5 * half_width, corner_y + 0.75 * (lower_outer - corner_y));
  set(kUpperInnerMid, 0, upper_inner);
  set(kLowerInnerMid, 0, lower_inner);
  set(kChin, 0, g.chin_y + 1.4 * jaw);
  set(kNoseBridge, 0, g.nose_bridge_y);
  set(kNoseTip, 0, 0);
  set(kNostrilR, -g.nostril_half_width, 3);
  set(kNostrilL, g.nostril_half_width, 3);
  return f;
}

}  // namespace avhmm::corpus
