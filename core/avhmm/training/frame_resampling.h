// Tracked marks onto a corpus's constant frame-rate grid: frames tracked at arbitrary times
// (a webcam in a page drops and jitters frames) and clips at another constant rate than the
// corpus's (talking_pd, Haskins EMA). Rows are frames [T, D] of any width D; a NaN row is a
// missing frame and stays missing: marks are never interpolated across a frame without them.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

// Frames tracked at times t_0 < t_1 < … < t_{T−1} (seconds, strictly increasing, finite; may
// start before 0) → frames [K, D] at the grid times τ_k = k / frame_rate_hz, k = 0..K−1,
// K = `frames` if > 0 (later frames are NaN), else floor(t_{T−1} · frame_rate_hz) + 1 (through
// the last tracked frame).
//   τ_k = t_i for some i:                  out_k = x_i
//   t_i < τ_k < t_{i+1}, t_{i+1} − t_i ≤ max_gap_s:
//                                          out_k = (1 − w) x_i + w x_{i+1},  w = (τ_k − t_i) / (t_{i+1} − t_i)
//   otherwise (a gap wider than max_gap_s, τ_k before t_0 or after t_{T−1}): out_k = NaN (missing)
// A NaN in an x it uses makes out_k NaN. Fails naming the field: times not increasing or
// not finite, `x` rows ≠ times, frame_rate_hz or max_gap_s not positive, no grid frame.
Result<Eigen::MatrixXd> resample_tracked_frames(const std::vector<double>& times_s,
                                                const Eigen::Ref<const Eigen::MatrixXd>& x, double frame_rate_hz,
                                                double max_gap_s, Eigen::Index frames = 0);

// The average rate of frames at times t_0 < t_1 < … (s, finite, at least 2): the intervals
// d_i = t_{i+1} − t_i longer than 1.5 × their median are gaps (frames missing) and left out,
//   rate = (number of the other intervals) / (their sum)
// snapped to a whole rate n or an NTSC rate n · 1000 / 1001 when within 1e-5 of it (relative;
// times written to the microsecond give the rate to ~1e-6, and a grid at exactly 25 fps
// falls on the frames a 25 fps clip kept) — the rate a variable-rate video's frames are
// resampled to (`corpus import video`): a 25 fps clip with frames dropped gives 25, a phone's
// jittered ~30 fps its mean. Fails naming
// the field: fewer than 2 times, times not increasing or not finite.
Result<double> average_frame_rate(const std::vector<double>& times_s);

// Rows of `x` (samples at `from_hz`, constant rate) linearly interpolated at t = k / to_hz for
// k < frames: with p = k · from_hz / to_hz, i = min(floor(p), T − 1), w = min(p − i, 1),
// out_k = (1 − w) x_i + w x_{i+1}, and x_{T−1} past the last sample. A NaN neighbour makes the
// frame NaN. The corpus importers' resampling of whole clips (no gaps, the last frame held).
Eigen::MatrixXd resample_constant_rate(const Eigen::Ref<const Eigen::MatrixXd>& x, double from_hz, double to_hz,
                                       Eigen::Index frames);

}  // namespace avhmm
