// Acoustic conditions: what a room, a crowd or a channel does to a voice, as one value type
// with a text form, applied to mono samples. The same conditions make the training copies
// of `avhmm train --augment` and the test mixtures of `avhmm degrade` (docs/robustness.md).
//
// Text forms (parse_condition, condition_name):
//   clean                  the signal as it is
//   pink:SNR               pink noise at SNR dB (noise.h)
//   babble:SNR[:TALKERS]   TALKERS (default 6) other voices at SNR dB; needs a voice bank
//   room:RT60[:DRR]        a synthetic room, RT60 s, direct-to-reverberant DRR dB (default 0; room.h)
//   phone                  the telephone band, 300-3400 Hz (band_limit.h)
//   band:LOW-HIGH          any band, Hz
//   gain:DB                level change in dB (clipping is the writer's business)
//   dc:OFFSET              a constant offset, full scale ±1
// Ranges for training copies (parse_condition_ranges): the same forms with a range
// LOW..HIGH in place of an SNR, RT60, DRR, gain or offset, drawn uniformly per utterance,
// comma-separated; or a named recipe (kNamedRecipes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

enum class ConditionKind { kClean, kPink, kBabble, kRoom, kBand, kGain, kDc };

struct AcousticCondition {
  ConditionKind kind = ConditionKind::kClean;
  double value = 0;      // pink, babble: SNR dB; room: RT60 s; gain: dB; dc: offset
  double drr_db = 0;     // room
  int talkers = 6;       // babble
  double low_hz = 300;   // band (phone: 300-3400)
  double high_hz = 3400;
};

Result<AcousticCondition> parse_condition(const std::string& text);
std::string condition_name(const AcousticCondition& condition);  // parse_condition's form

// Voices for babble: mono samples at the rate of the signals they are mixed with.
using VoiceBank = std::vector<std::vector<float>>;

// x [S] at sample_rate_hz under `condition`, drawn from `seed` (noise, room); y [S]. Babble
// needs a non-empty `voices`.
Result<std::vector<float>> apply_condition(const std::vector<float>& x, double sample_rate_hz,
                                           const AcousticCondition& condition, std::uint64_t seed,
                                           const VoiceBank* voices = nullptr);

// A condition whose numbers are ranges [low, high] (low == high: fixed).
struct ConditionRange {
  AcousticCondition low, high;
};

// "pink:5..20,babble:5..15,room:0.2..0.8,phone" or a name of kNamedRecipes.
Result<std::vector<ConditionRange>> parse_condition_ranges(const std::string& text);
std::string condition_range_name(const ConditionRange& range);

// One draw of a range, from a value in [0, 1) per number (the caller's seeded Random).
AcousticCondition draw_condition(const ConditionRange& range, double u);

struct NamedRecipe {
  const char* name;
  const char* conditions;
  const char* help;
};
// "every-room": the recipe the shipped models are trained with (docs/robustness.md).
extern const std::vector<NamedRecipe> kNamedRecipes;

// True when any condition needs a voice bank.
bool needs_voices(const std::vector<ConditionRange>& ranges);

}  // namespace avhmm
