#include "avhmm/training/take_corpus.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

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
    if (!std::isfinite(t)) return Status::Error("take: frame " + std::to_string(f) + " has a non-finite time");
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
    if (!(std::isfinite(x.start_s) && std::isfinite(x.end_s) && x.end_s >= x.start_s))
      return Status::Error(at + ": span " + number(x.start_s) + " .. " + number(x.end_s) +
                           " s, expected finite times with end >= start");
    const bool has_wall = !std::isnan(x.wall_start_s) || !std::isnan(x.wall_end_s);
    if (has_wall && !(std::isfinite(x.wall_start_s) && std::isfinite(x.wall_end_s) && x.wall_end_s >= x.wall_start_s))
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

}  // namespace

Status validate(const TakeOptions& o) {
  if (!(std::isfinite(o.frame_rate_hz) && o.frame_rate_hz > 0))
    return Status::Error("take options: frame rate " + number(o.frame_rate_hz) + " Hz is not a positive number");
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
  for (const TakeSentence& sentence : take.sentences) {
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
    u.samples = audio_span(take, f0, f1);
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
  if (!take.sentences.empty() && !std::isnan(take.sentences[0].wall_start_s)) {
    const TakeSentence &first = take.sentences.front(), &last = take.sentences.back();
    const double wall = last.wall_end_s - first.wall_start_s;
    if (wall >= options.min_drift_span_s) out.clock_drift = (last.end_s - first.start_s) / wall - 1;
  }
  out.in_sync = !(std::abs(out.clock_drift) > options.max_clock_drift);
  return out;
}

}  // namespace avhmm
