#include "avhmm/augment/condition.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "avhmm/augment/band_limit.h"
#include "avhmm/augment/noise.h"
#include "avhmm/augment/room.h"

namespace avhmm {

const std::vector<NamedRecipe> kNamedRecipes = {
    {"every-room", "pink:5..20,babble:5..15,room:0.2..0.8,phone",
     "one copy each: pink noise 5-20 dB, 6-talker babble 5-15 dB, a room of RT60 0.2-0.8 s, the telephone band"},
};

namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.push_back("");
  return parts;
}

// A number or a range "LOW..HIGH" into low / high.
bool parse_range(const std::string& text, double* low, double* high) {
  const size_t dots = text.find("..");
  const auto number = [](const std::string& s, double* out) {
    if (s.empty()) return false;
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(*out);
  };
  if (dots == std::string::npos) return number(text, low) && (*high = *low, true);
  return number(text.substr(0, dots), low) && number(text.substr(dots + 2), high) && *low <= *high;
}

std::string format(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

Status check_values(const AcousticCondition& c, const std::string& text) {
  const auto bad = [&](const std::string& what) {
    return Status::Error("condition '" + text + "': " + what);
  };
  switch (c.kind) {
    case ConditionKind::kPink:
    case ConditionKind::kBabble:
      if (!(c.value >= -20 && c.value <= 60)) return bad("SNR " + format(c.value) + " dB, expected -20..60");
      if (c.talkers < 1 || c.talkers > 100) return bad("talkers " + std::to_string(c.talkers) + ", expected 1..100");
      break;
    case ConditionKind::kRoom: {
      RoomOptions room;
      room.rt60_s = c.value;
      room.drr_db = c.drr_db;
      const Status status = validate_room_options(room);
      if (!status.ok()) return bad(status.message());
      break;
    }
    case ConditionKind::kBand:
      if (!(c.low_hz >= 0 && c.low_hz < c.high_hz)) return bad("band, expected 0 <= LOW < HIGH Hz");
      break;
    case ConditionKind::kGain:
      if (!(c.value >= -60 && c.value <= 40)) return bad("gain " + format(c.value) + " dB, expected -60..40");
      break;
    case ConditionKind::kDc:
      if (!(c.value >= -0.5 && c.value <= 0.5)) return bad("offset " + format(c.value) + ", expected -0.5..0.5");
      break;
    case ConditionKind::kClean: break;
  }
  return Status::Ok();
}

// Parses one condition whose numbers may be ranges.
Result<ConditionRange> parse_one(const std::string& text) {
  const std::vector<std::string> parts = split(text, ':');
  const std::string& kind = parts.empty() ? text : parts[0];
  const auto bad = [&](const std::string& what) {
    return Status::Error("condition '" + text + "': " + what +
                         " (expected clean, pink:SNR, babble:SNR[:TALKERS], room:RT60[:DRR], phone, band:LOW-HIGH, "
                         "gain:DB or dc:OFFSET)");
  };
  ConditionRange r;
  const auto number = [&](size_t i, double* low, double* high) { return i < parts.size() && parse_range(parts[i], low, high); };
  const auto arity = [&](size_t min, size_t max) { return parts.size() >= min && parts.size() <= max; };
  if (kind == "clean" && arity(1, 1)) {
    r.low.kind = ConditionKind::kClean;
  } else if ((kind == "pink" || kind == "babble") && arity(2, kind == "pink" ? 2 : 3)) {
    r.low.kind = kind == "pink" ? ConditionKind::kPink : ConditionKind::kBabble;
    if (!number(1, &r.low.value, &r.high.value)) return bad("SNR is not a number or LOW..HIGH");
    if (parts.size() == 3) {
      char* end = nullptr;
      const long talkers = std::strtol(parts[2].c_str(), &end, 10);
      if (parts[2].empty() || *end != '\0') return bad("talkers is not a whole number");
      r.low.talkers = static_cast<int>(std::max(-1L, std::min(talkers, 1000L)));
    }
  } else if (kind == "room" && arity(2, 3)) {
    r.low.kind = ConditionKind::kRoom;
    if (!number(1, &r.low.value, &r.high.value)) return bad("RT60 is not a number or LOW..HIGH");
    if (parts.size() == 3 && !number(2, &r.low.drr_db, &r.high.drr_db)) return bad("DRR is not a number or LOW..HIGH");
  } else if (kind == "phone" && arity(1, 1)) {
    r.low.kind = ConditionKind::kBand;
  } else if (kind == "band" && arity(2, 2)) {
    r.low.kind = ConditionKind::kBand;
    const size_t dash = parts[1].find('-');
    double unused = 0;
    if (dash == std::string::npos || !parse_range(parts[1].substr(0, dash), &r.low.low_hz, &unused) ||
        !parse_range(parts[1].substr(dash + 1), &r.low.high_hz, &unused))
      return bad("the band is not LOW-HIGH in Hz");
  } else if ((kind == "gain" || kind == "dc") && arity(2, 2)) {
    r.low.kind = kind == "gain" ? ConditionKind::kGain : ConditionKind::kDc;
    if (!number(1, &r.low.value, &r.high.value)) return bad("the value is not a number or LOW..HIGH");
  } else {
    return bad("unknown condition or wrong number of fields");
  }
  // Only value and drr_db can be ranges (parse_range set both ends, or neither: both 0);
  // every other field is the same at both ends.
  const double value = r.high.value, drr = r.high.drr_db;
  r.high = r.low;
  r.high.value = value;
  r.high.drr_db = drr;
  AVHMM_RETURN_IF_ERROR(check_values(r.low, text));
  AVHMM_RETURN_IF_ERROR(check_values(r.high, text));
  return r;
}

}  // namespace

Result<AcousticCondition> parse_condition(const std::string& text) {
  ConditionRange r;
  AVHMM_ASSIGN(r, parse_one(text));
  if (r.low.value != r.high.value || r.low.drr_db != r.high.drr_db)
    return Status::Error("condition '" + text + "': a range, expected one value");
  return r.low;
}

std::string condition_name(const AcousticCondition& c) {
  switch (c.kind) {
    case ConditionKind::kClean: return "clean";
    case ConditionKind::kPink: return "pink:" + format(c.value);
    case ConditionKind::kBabble: return "babble:" + format(c.value) + (c.talkers != 6 ? ":" + std::to_string(c.talkers) : "");
    case ConditionKind::kRoom: return "room:" + format(c.value) + (c.drr_db != 0 ? ":" + format(c.drr_db) : "");
    case ConditionKind::kBand:
      if (c.low_hz == 300 && c.high_hz == 3400) return "phone";
      return "band:" + format(c.low_hz) + "-" + format(c.high_hz);
    case ConditionKind::kGain: return "gain:" + format(c.value);
    case ConditionKind::kDc: return "dc:" + format(c.value);
  }
  return "?";
}

Result<std::vector<float>> apply_condition(const std::vector<float>& x, double rate, const AcousticCondition& c,
                                           std::uint64_t seed, const VoiceBank* voices) {
  AVHMM_RETURN_IF_ERROR(check_values(c, condition_name(c)));
  const int n = static_cast<int>(x.size());
  switch (c.kind) {
    case ConditionKind::kClean: return x;
    case ConditionKind::kPink: return mix_at_snr(x, pink_noise(n, seed), c.value);
    case ConditionKind::kBabble: {
      if (!voices || voices->empty())
        return Status::Error("condition '" + condition_name(c) + "': babble needs a bank of voices (none given)");
      std::vector<float> noise;
      AVHMM_ASSIGN(noise, babble(*voices, c.talkers, n, seed, rate));
      return mix_at_snr(x, noise, c.value);
    }
    case ConditionKind::kRoom: {
      RoomOptions room;
      room.rt60_s = c.value;
      room.drr_db = c.drr_db;
      room.sample_rate_hz = rate;
      room.seed = seed;
      return reverberate(x, room);
    }
    case ConditionKind::kBand: return band_limit(x, rate, c.low_hz, c.high_hz);
    case ConditionKind::kGain: {
      std::vector<float> y = x;
      const float g = static_cast<float>(std::pow(10.0, c.value / 20.0));
      for (float& v : y) v *= g;
      return y;
    }
    case ConditionKind::kDc: {
      std::vector<float> y = x;
      for (float& v : y) v += static_cast<float>(c.value);
      return y;
    }
  }
  return Status::Error("condition: unknown kind");
}

Result<std::vector<ConditionRange>> parse_condition_ranges(const std::string& text) {
  for (const NamedRecipe& recipe : kNamedRecipes)
    if (text == recipe.name) return parse_condition_ranges(recipe.conditions);
  std::vector<ConditionRange> ranges;
  for (const std::string& part : split(text, ',')) {
    ConditionRange r;
    AVHMM_ASSIGN(r, parse_one(part));
    ranges.push_back(r);
  }
  if (ranges.empty()) return Status::Error("conditions: none given (expected e.g. pink:5..20,room:0.2..0.8 or every-room)");
  return ranges;
}

std::string condition_range_name(const ConditionRange& r) {
  std::string low = condition_name(r.low);
  if (r.low.value == r.high.value && r.low.drr_db == r.high.drr_db) return low;
  std::string name = low.substr(0, low.find(':')) + ":" + format(r.low.value) + ".." + format(r.high.value);
  if (r.low.kind == ConditionKind::kBabble && r.low.talkers != 6) name += ":" + std::to_string(r.low.talkers);
  if (r.low.kind == ConditionKind::kRoom && (r.low.drr_db != 0 || r.high.drr_db != 0))
    name += ":" + format(r.low.drr_db) + (r.low.drr_db != r.high.drr_db ? ".." + format(r.high.drr_db) : "");
  return name;
}

AcousticCondition draw_condition(const ConditionRange& r, double u) {
  AcousticCondition c = r.low;
  c.value = r.low.value + u * (r.high.value - r.low.value);
  c.drr_db = r.low.drr_db + u * (r.high.drr_db - r.low.drr_db);
  return c;
}

bool needs_voices(const std::vector<ConditionRange>& ranges) {
  for (const ConditionRange& r : ranges)
    if (r.low.kind == ConditionKind::kBabble) return true;
  return false;
}

}  // namespace avhmm
