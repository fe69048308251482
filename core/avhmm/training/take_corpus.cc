#include "avhmm/training/take_corpus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "avhmm/frontend/bandlimited_resampling.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/training/frame_resampling.h"
#include "avhmm/training/ibug68_layout.h"

namespace avhmm {

namespace {

std::string number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// Clock times beyond this (s, ~30 years) are not a take's: they would overflow the sample
// frame arithmetic.
constexpr double kMaxTime_s = 1e9;

Status validate_take(const Take& take, Eigen::Index width) {
  if (!(std::isfinite(take.sample_rate_hz) && take.sample_rate_hz > 0))
    return Status::Error("take: sample rate " + number(take.sample_rate_hz) + " Hz is not a positive number");
  for (size_t i = 0; i < take.samples.size(); ++i)
    if (!std::isfinite(take.samples[i])) return Status::Error("take: audio sample " + std::to_string(i) + " is not finite");
  const auto frames = static_cast<Eigen::Index>(take.frame_times_s.size());
  if (take.marks.rows() != frames || (frames > 0 && take.marks.cols() != width))
    return Status::Error("take: marks are [" + std::to_string(take.marks.rows()) + ", " + std::to_string(take.marks.cols()) +
                         "], expected one row of " + std::to_string(width) + " per tracked frame (" + std::to_string(frames) +
                         ")");
  for (Eigen::Index f = 0; f < frames; ++f) {
    const double t = take.frame_times_s[f];
    if (!(std::abs(t) <= kMaxTime_s)) return Status::Error("take: frame " + std::to_string(f) + " has time " + number(t) + " s, expected a finite time within 1e9 s");
    if (f > 0 && !(t > take.frame_times_s[f - 1]))
      return Status::Error("take: frame " + std::to_string(f) + " at " + number(t) + " s is not after frame " +
                           std::to_string(f - 1) + " at " + number(take.frame_times_s[f - 1]) +
                           " s (times must increase)");
  }
  std::set<std::string> ids;
  for (size_t s = 0; s < take.sentences.size(); ++s) {
    const TakeSentence& x = take.sentences[s];
    const std::string at = "take: sentence " + std::to_string(s) + " (" + x.id + ")";
    if (x.id.empty() || x.id.find_first_of("/\\") != std::string::npos || x.id[0] == '.')
      return Status::Error(at + ": id \"" + x.id + "\" is not a plain file stem");
    if (!ids.insert(x.id).second) return Status::Error(at + ": id \"" + x.id + "\" appears twice");
    if (!(std::abs(x.start_s) <= kMaxTime_s && std::abs(x.end_s) <= kMaxTime_s && x.end_s >= x.start_s))
      return Status::Error(at + ": span " + number(x.start_s) + " .. " + number(x.end_s) +
                           " s, expected finite times with end >= start");
    const bool has_wall = !std::isnan(x.wall_start_s) || !std::isnan(x.wall_end_s);
    if (has_wall && !(std::abs(x.wall_start_s) <= kMaxTime_s && std::abs(x.wall_end_s) <= kMaxTime_s && x.wall_end_s >= x.wall_start_s))
      return Status::Error(at + ": wall-clock span " + number(x.wall_start_s) + " .. " + number(x.wall_end_s) +
                           " s, expected finite times with end >= start (or neither)");
    if (has_wall != !std::isnan(take.sentences[0].wall_start_s))
      return Status::Error(at + (has_wall ? " has" : " has no") + " wall-clock times but sentence 0 " +
                           (has_wall ? "has none" : "has them") + ": expected them on every sentence or none");
  }
  return Status::Ok();
}

// The samples of sample frames [f0, f1) of the clock; zeros outside the recording.
std::vector<float> audio_span(const Take& take, std::int64_t f0, std::int64_t f1) {
  std::vector<float> out(static_cast<size_t>(std::max<std::int64_t>(0, f1 - f0)), 0.0f);
  const std::int64_t begin = take.audio_start_frame, end = begin + static_cast<std::int64_t>(take.samples.size());
  for (std::int64_t f = std::max(f0, begin); f < std::min(f1, end); ++f) out[f - f0] = take.samples[f - begin];
  return out;
}

// The `count` frames with a face (finite rows of `faces`) of lowest c0, sorted.
Result<std::vector<int>> quietest_frames(const TrainingUtterance& u, double frame_rate_hz, int count) {
  MfccOptions mfcc;
  mfcc.sample_rate_hz = u.sample_rate_hz;
  mfcc.frame_rate_hz = frame_rate_hz;
  mfcc.include_c0 = true;
  // The default band (to 5512.5 Hz) needs 11025 Hz or more; a lower rate (a telephone
  // microphone) only narrows the band c0 sums over.
  mfcc.high_freq_hz = std::min(mfcc.high_freq_hz, u.sample_rate_hz / 2);
  auto frames = compute_mfcc(u.samples.data(), u.samples.size(), mfcc);
  if (!frames.ok()) return Status::Error("utterance " + u.id + ": " + frames.message());
  std::vector<int> candidates;
  const Eigen::Index n = std::min(u.faces.rows(), frames->rows());
  for (Eigen::Index t = 0; t < n; ++t)
    if (u.faces.row(t).allFinite()) candidates.push_back(static_cast<int>(t));
  std::stable_sort(candidates.begin(), candidates.end(), [&](int a, int b) { return (*frames)(a, 0) < (*frames)(b, 0); });
  candidates.resize(std::min(candidates.size(), static_cast<size_t>(count)));
  std::sort(candidates.begin(), candidates.end());
  return candidates;
}


// The camera's clock against the audio clock (take_corpus.h, Clock drift): A, wall → audio,
// piecewise linear through `wall` / `audio` (strictly increasing both), and c.
struct ClockMap {
  std::vector<double> wall, audio;
  double offset = 0;  // c: camera time = wall + c
  double max_slope = 1;

  // A(w), the end pieces extended.
  double audio_at(double w) const {
    const size_t n = wall.size();
    size_t i = static_cast<size_t>(std::upper_bound(wall.begin(), wall.end(), w) - wall.begin());
    i = std::min(std::max<size_t>(i, 1), n - 1);
    const double slope = (audio[i] - audio[i - 1]) / (wall[i] - wall[i - 1]);
    return audio[i - 1] + slope * (w - wall[i - 1]);
  }
};

// Douglas–Peucker: marks in `keep` the points of (x, y) [first, last] the polyline needs to
// stay within `tolerance` (in y) of every point.
void simplify(const std::vector<double>& x, const std::vector<double>& y, size_t first, size_t last, double tolerance,
              std::vector<bool>& keep) {
  if (last <= first + 1) return;
  const double slope = (y[last] - y[first]) / (x[last] - x[first]);
  size_t worst = first;
  double worst_error = tolerance;
  for (size_t i = first + 1; i < last; ++i) {
    const double error = std::abs(y[i] - (y[first] + slope * (x[i] - x[first])));
    if (error > worst_error) worst_error = error, worst = i;
  }
  if (worst == first) return;
  keep[worst] = true;
  simplify(x, y, first, worst, tolerance, keep);
  simplify(x, y, worst, last, tolerance, keep);
}

Result<ClockMap> clock_map(const Take& take, double tolerance) {
  std::vector<std::pair<double, double>> presses;  // (wall, audio)
  for (const TakeSentence& s : take.sentences) {
    presses.emplace_back(s.wall_start_s, s.start_s);
    presses.emplace_back(s.wall_end_s, s.end_s);
  }
  std::stable_sort(presses.begin(), presses.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> wall, audio;
  for (const auto& [w, a] : presses) {
    if (!wall.empty() && a < audio.back() - tolerance)
      return Status::Error("take: the press at " + number(a) + " s on the audio clock (" + number(w) +
                           " s on the wall clock) comes before the one at " + number(audio.back()) +
                           " s: expected the audio times to rise with the wall times");
    if (!wall.empty() && (w - wall.back() < 1e-3 || a <= audio.back())) continue;  // the same press (Next ends one sentence, starts the next)
    wall.push_back(w);
    audio.push_back(a);
  }
  ClockMap map;
  map.offset = take.sentences.front().start_s - take.sentences.front().wall_start_s;
  std::vector<bool> keep(wall.size(), false);
  keep.front() = keep.back() = true;
  simplify(wall, audio, 0, wall.size() - 1, tolerance, keep);
  for (size_t i = 0; i < wall.size(); ++i)
    if (keep[i]) map.wall.push_back(wall[i]), map.audio.push_back(audio[i]);
  map.max_slope = 0;
  for (size_t i = 1; i < map.wall.size(); ++i)
    map.max_slope = std::max(map.max_slope, (map.audio[i] - map.audio[i - 1]) / (map.wall[i] - map.wall[i - 1]));
  return map;
}

// The audio of camera clock frames [f0, f1) (take_corpus.h, Clock drift).
Result<std::vector<float>> corrected_audio_span(const Take& take, const ClockMap& map, std::int64_t f0, std::int64_t f1) {
  const double rate = take.sample_rate_hz;
  std::vector<double> positions(static_cast<size_t>(std::max<std::int64_t>(0, f1 - f0)));
  for (size_t m = 0; m < positions.size(); ++m)
    positions[m] = map.audio_at(static_cast<double>(f0 + static_cast<std::int64_t>(m)) / rate - map.offset) * rate -
                   static_cast<double>(take.audio_start_frame);
  return resample_bandlimited(take.samples.data(), take.samples.size(), positions, 0.9 * std::min(1.0, 1 / map.max_slope));
}

}  // namespace

Status validate(const TakeOptions& o) {
  if (!(o.frame_rate_hz > 0 && o.frame_rate_hz <= 1000))
    return Status::Error("take options: frame rate " + number(o.frame_rate_hz) + " Hz, expected a rate in (0, 1000]");
  if (!(o.max_sentence_s > 0 && o.max_sentence_s <= 3600))
    return Status::Error("take options: max sentence " + number(o.max_sentence_s) + " s, expected (0, 3600]");
  if (!(std::isfinite(o.max_gap_s) && o.max_gap_s > 0))
    return Status::Error("take options: max gap " + number(o.max_gap_s) + " s is not a positive number");
  if (!(o.min_face_fraction >= 0 && o.min_face_fraction <= 1))
    return Status::Error("take options: min face fraction " + number(o.min_face_fraction) + " is not in [0, 1]");
  if (!(o.held_out_fraction >= 0 && o.held_out_fraction < 1))
    return Status::Error("take options: held-out fraction " + number(o.held_out_fraction) + " is not in [0, 1)");
  if (o.neutral_frames < 1) return Status::Error("take options: neutral frames " + std::to_string(o.neutral_frames) + ", expected at least 1");
  if (!(o.min_seconds >= 0) || o.min_utterances < 0) return Status::Error("take options: min seconds and min utterances must not be negative");
  if (!(o.max_clock_drift >= 0)) return Status::Error("take options: max clock drift " + number(o.max_clock_drift) + " is not a number >= 0");
  if (!(o.min_drift_span_s > 0)) return Status::Error("take options: min drift span " + number(o.min_drift_span_s) + " s is not a positive number");
  if (!(std::isfinite(o.drift_tolerance_s) && o.drift_tolerance_s > 0))
    return Status::Error("take options: drift tolerance " + number(o.drift_tolerance_s) + " s is not a positive number");
  return Status::Ok();
}

Result<TakeCorpus> take_to_corpus(const Take& take, const TakeOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate(options));
  TakeCorpus out;
  out.corpus.name = "take";
  out.corpus.layout = ibug68_layout(options.frame_rate_hz);
  const Eigen::Index width = out.corpus.layout.marks.face_size();
  AVHMM_RETURN_IF_ERROR(validate_take(take, width));
  const double rate = take.sample_rate_hz, fps = options.frame_rate_hz;
  if (!take.sentences.empty() && !std::isnan(take.sentences[0].wall_start_s)) {
    const TakeSentence &first = take.sentences.front(), &last = take.sentences.back();
    const double wall = last.wall_end_s - first.wall_start_s;
    if (wall >= options.min_drift_span_s) out.clock_drift = (last.end_s - first.start_s) / wall - 1;
  }
  out.in_sync = !(std::abs(out.clock_drift) > options.max_clock_drift);
  ClockMap map;
  if (std::isfinite(out.clock_drift)) {
    auto built = clock_map(take, options.drift_tolerance_s);
    if (!built.ok()) return built.status();
    map = std::move(built).value();
    double shift = 0;
    for (size_t i = 0; i < map.wall.size(); ++i) shift = std::max(shift, std::abs(map.wall[i] + map.offset - map.audio[i]));
    // A single press left (the audio clock stood still), or a piece running at under half or
    // over twice the camera's rate (no drift explains it: a broken take, far out of sync), is
    // left as it is, and so is a take already in step to half a sample, cut exactly as
    // without the wall times.
    double min_slope = std::numeric_limits<double>::infinity();
    for (size_t i = 1; i < map.wall.size(); ++i)
      min_slope = std::min(min_slope, (map.audio[i] - map.audio[i - 1]) / (map.wall[i] - map.wall[i - 1]));
    const bool plausible = map.wall.size() >= 2 && min_slope >= 0.5 && map.max_slope <= 2;
    if (!plausible) out.in_sync = false;
    out.clock_corrected = plausible && shift >= 0.5 / rate;
    if (out.clock_corrected) {
      out.clock_pieces = static_cast<int>(map.wall.size()) - 1;
      out.clock_shift_s = shift;
    }
  }
  for (const TakeSentence& taken : take.sentences) {
    TakeSentence sentence = taken;
    if (out.clock_corrected) {  // on the camera's clock
      sentence.start_s = taken.wall_start_s + map.offset;
      sentence.end_s = taken.wall_end_s + map.offset;
    }
    if (sentence.end_s - sentence.start_s > options.max_sentence_s) {  // Stop not pressed: not a sentence read
      out.left.push_back(sentence.id);
      continue;
    }
    const int count = static_cast<int>(std::floor((sentence.end_s - sentence.start_s) * fps));
    std::vector<double> times;
    std::vector<Eigen::Index> rows;
    for (size_t f = 0; f < take.frame_times_s.size(); ++f) {
      const double t = take.frame_times_s[f];
      if (t >= sentence.start_s - options.max_gap_s && t <= sentence.end_s + options.max_gap_s) {
        times.push_back(t - sentence.start_s);
        rows.push_back(static_cast<Eigen::Index>(f));
      }
    }
    if (times.empty() || count < 2) {
      out.left.push_back(sentence.id);
      continue;
    }
    Eigen::MatrixXd tracked(static_cast<Eigen::Index>(rows.size()), width);
    for (size_t i = 0; i < rows.size(); ++i) tracked.row(static_cast<Eigen::Index>(i)) = take.marks.row(rows[i]);
    auto faces = resample_tracked_frames(times, tracked, fps, options.max_gap_s, count);
    if (!faces.ok()) return Status::Error("take: sentence " + sentence.id + ": " + faces.message());
    int with_face = 0;
    for (Eigen::Index t = 0; t < count; ++t) with_face += faces->row(t).allFinite() ? 1 : 0;
    const double fraction = static_cast<double>(with_face) / count;
    if (with_face == 0 || fraction < options.min_face_fraction) {
      out.left.push_back(sentence.id);
      continue;
    }
    TrainingUtterance u;
    u.id = sentence.id;
    u.sample_rate_hz = rate;
    u.faces = std::move(faces).value();
    const auto f0 = static_cast<std::int64_t>(std::llround(sentence.start_s * rate));
    const auto f1 = static_cast<std::int64_t>(std::llround((sentence.start_s + count / fps) * rate));
    if (out.clock_corrected) {
      auto samples = corrected_audio_span(take, map, f0, f1);
      if (!samples.ok()) return Status::Error("take: sentence " + sentence.id + ": " + samples.message());
      u.samples = std::move(samples).value();
    } else {
      u.samples = audio_span(take, f0, f1);
    }
    auto neutral = quietest_frames(u, fps, options.neutral_frames);
    if (!neutral.ok()) return neutral.status();
    u.neutral_frames = std::move(neutral).value();
    out.corpus.utterances.push_back(std::move(u));
    out.texts.push_back(sentence.text);
    out.face_fractions.push_back(fraction);
    out.seconds += count / fps;
  }
  const int kept = static_cast<int>(out.corpus.utterances.size());
  if (kept >= 2)
    out.held_out = std::min(kept - 1, std::max(1, static_cast<int>(std::lround(options.held_out_fraction * kept))));
  out.enough = out.seconds >= options.min_seconds && kept >= options.min_utterances;
  return out;
}

}  // namespace avhmm
