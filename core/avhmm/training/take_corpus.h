// A take of the page's "Train on my voice" panel → the training corpus it trains on. One
// implementation for the page (wasm takeToCorpus, web/train/take.js) and for `avhmm corpus
// import session` (a take the page saved, docs/session-format.md), so that both build the
// same utterances from the same recording.
//
// A take, in seconds on the page's AudioContext clock (its frames: see Clock drift):
//   audio     samples [S] at sample_rate_hz; sample i was captured at (audio_start_frame + i)
//             / sample_rate_hz s; time outside [0, S) counts as silence (zeros)
//   frames    every tracked video frame: times t_0 < t_1 < … [T] (with wall times: on the
//             camera's clock, see Clock drift) and its marks [T, P·2]
//             (face_mesh_to_marks of its face-mesh vertices; NaN rows: no face found)
//   sentences what was read, {id, text, start_s, end_s} (the Record / Next / Stop presses),
//             optionally also the presses on the wall clock (performance.now(), seconds)
// Each sentence becomes one utterance of K = floor((end − start) · frame_rate_hz) frames
// (sentences with K < 2, longer than max_sentence_s or with no tracked frame within
// max_gap_s of it are left out):
//   faces     resample_tracked_frames of the frames with start − gap ≤ t ≤ end + gap, their
//             times taken from start, onto τ_k = k / frame_rate_hz, k < K (NaN over gaps
//             wider than max_gap_s and where no face was found)
//   samples   the audio of [start, start + K / frame_rate_hz): sample frames
//             round(start · rate) .. round((start + K / frame_rate_hz) · rate) − 1
//   neutral   its `neutral_frames` quietest frames with a face: lowest c0 of the core's MFCC
//             front end (frame rate frame_rate_hz, c0 included, the band capped at the
//             Nyquist frequency below 11025 Hz, other options default) in
//             frames [0, min(K, audio frames)), ties in frame order, returned sorted. A
//             take's sentences are cut by button presses, which may fall mid-word, so its
//             first and last frames (the GRID importer's rule) need not be at rest.
// A sentence with a face in fewer than min_face_fraction of its K frames is left out. The
// last held_out = max(1, round(held_out_fraction · kept)) kept sentences are the page's
// held-out set (scored, not trained on), when at least two are kept.
//
// Clock drift: the microphone's clock (the AudioContext's, which labels the samples and reads
// the presses' start_s / end_s) and the camera's (performance.now(), wall_*_s) run apart: when
// the audio thread is starved (an overloaded machine) the audio clock falls behind, 2–11 %
// was seen; real devices drift by ~1e-4. Uncorrected, the sound slides against the lips and a
// model trained on it follows the voice poorly. Over the take, first press to last,
//   drift = (end_s(last) − start_s(first)) / (wall_end_s(last) − wall_start_s(first)) − 1
// (NaN when the wall times are absent or span under min_drift_span_s: each press is read to
// an audio callback, ~10 ms, so a short take cannot tell).
//
// Correction (whenever the drift is measured and the map below moves a press by half a
// sample or more; else the take is cut as it is): the take is put on the camera's clock, the
// wall clock shifted to agree with the audio clock at the first press,
//   camera time L = w + c,  c = start_s(first) − wall_start_s(first),
// on which the page labels its frames when the take has wall times (capture.js pins the
// offset at Record; frame times are then camera times, not audio-clock times). The presses
// pair the clocks: the points (wall, audio) of every press, sorted by wall time, simplified
// (Douglas–Peucker) to the fewest that stay within drift_tolerance_s of them all, give a
// piecewise-linear A: wall → audio clock (extended past the ends by the end pieces; one
// piece when the drift is constant). Then
//   sentence  start = wall_start_s + c, end = wall_end_s + c (its frames, K and cut as above)
//   samples   output clock frame f (camera time f / rate) reads the recording at input sample
//             A(f / rate − c) · rate − audio_start_frame, band-limited (resample_bandlimited,
//             cutoff 0.9 · min(1, 1 / steepest piece's slope): no aliasing when read faster)
// A take is in sync (the page trains on it) unless |drift| > max_clock_drift: beyond 15 %
// the machine was too starved for the audio to be worth correcting (dropouts, not a rate).
// A map with a piece under half or over twice the camera's rate is no drift at all: the take
// is out of sync and cut as it is, uncorrected.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/option_fields.h"
#include "avhmm/common/result.h"
#include "avhmm/training/training_corpus.h"

namespace avhmm {

struct TakeSentence {
  std::string id;    // a plain file stem, unique in the take ("s01")
  std::string text;  // what was read (informative)
  double start_s = 0, end_s = 0;
  // The same presses on the wall clock; NaN: not recorded (a session saved before they were).
  double wall_start_s = std::numeric_limits<double>::quiet_NaN();
  double wall_end_s = std::numeric_limits<double>::quiet_NaN();
};

struct Take {
  double sample_rate_hz = 0;
  std::int64_t audio_start_frame = 0;  // the clock's sample frame of samples[0]
  std::vector<float> samples;          // mono, full scale ±1
  std::vector<double> frame_times_s;   // [T], strictly increasing
  Eigen::MatrixXd marks;               // [T, 60]: the iBUG-68 marks of ibug68_layout, NaN rows = no face
  std::vector<TakeSentence> sentences;
};

// The page's rules for a take (web/train/take.js uses these defaults; a saved session
// records the values it was built with).
struct TakeOptions {
  double frame_rate_hz = 25;         // the corpus's (GRID's and the shipped model's)
  double max_gap_s = 0.25;           // a tracker gap up to this is bridged linearly (the mesh may lag the camera)
  double min_face_fraction = 0.5;    // a sentence with a face in fewer of its frames is left out
  int neutral_frames = 6;            // quietest frames per sentence that make its neutral face
  double held_out_fraction = 0.2;    // the last ~20 % of the kept sentences score the model
  double min_seconds = 30;           // the page refuses to train on less speech with a face…
  int min_utterances = 5;            // …or fewer sentences (at least 4 to train on and 1 to score)
  double max_clock_drift = 0.15;     // …or on a take whose audio clock drifted more (see above; less is corrected)
  double min_drift_span_s = 10;      // the drift is judged (and corrected) over a take of at least this wall time
  double drift_tolerance_s = 0.02;   // the clock map's pieces stay this close to every press (a press is read to ~10 ms)
  double max_sentence_s = 60;        // a longer sentence is left out (Next or Stop not pressed; the page's are ~3 s)

  // The one definition of the fields above (common/option_fields.h): the wasm takeToCorpus /
  // takeOptions options (camelCase) and a saved session's "options" (session-format.md).
  // No CLI flags: `corpus import session` takes the options the session recorded.
  template <class Self, class Visitor>
  static void Fields(Self& o, Visitor&& v) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    v(FieldInfo{"frame_rate_hz", "Hz", "Frame rate of the corpus the take becomes, in (0, 1000]", 0, 1000, kNoFlag},
      o.frame_rate_hz);
    v(FieldInfo{"max_gap_s", "s", "A tracker gap up to this is bridged linearly (> 0)", 0, kInf, kNoFlag}, o.max_gap_s);
    v(FieldInfo{"min_face_fraction", "", "A sentence with a face in fewer of its frames is left out", 0, 1, kNoFlag},
      o.min_face_fraction);
    v(FieldInfo{"neutral_frames", "", "Quietest frames per sentence that make its neutral face", 1, 100000, kNoFlag},
      o.neutral_frames);
    v(FieldInfo{"held_out_fraction", "", "The last this fraction of the kept sentences score the model, in [0, 1)", 0, 1,
                kNoFlag},
      o.held_out_fraction);
    v(FieldInfo{"min_seconds", "s", "The page refuses to train on less speech with a face", 0, kInf, kNoFlag},
      o.min_seconds);
    v(FieldInfo{"min_utterances", "", "… or on fewer sentences", 0, 100000, kNoFlag}, o.min_utterances);
    v(FieldInfo{"max_clock_drift", "", "… or on a take whose audio clock drifted more (less is corrected)", 0, kInf,
                kNoFlag},
      o.max_clock_drift);
    v(FieldInfo{"min_drift_span_s", "s", "The drift is judged over a take of at least this wall time (> 0)", 0, kInf,
                kNoFlag},
      o.min_drift_span_s);
    v(FieldInfo{"drift_tolerance_s", "s", "The clock map's pieces stay this close to every press (> 0)", 0, kInf,
                kNoFlag},
      o.drift_tolerance_s);
    v(FieldInfo{"max_sentence_s", "s", "A longer sentence is left out, in (0, 3600]", 0, 3600, kNoFlag},
      o.max_sentence_s);
  }
};

// Fails naming the bad value (frame rate not in (0, 1000] Hz, gap not positive, fraction
// outside [0, 1], …).
Status validate(const TakeOptions& options);

struct TakeCorpus {
  // The kept sentences in take order; layout ibug68_layout(frame_rate_hz) (neutral:
  // utterance_frames), name "take". Empty when no sentence is kept.
  TrainingCorpus corpus;
  std::vector<std::string> texts;     // of corpus.utterances
  std::vector<double> face_fractions; // of corpus.utterances
  std::vector<std::string> left;      // ids of the sentences left out, in take order
  double seconds = 0;                 // Σ K / frame_rate_hz over the kept sentences
  int held_out = 0;                   // the last held_out utterances are the page's held-out set (0 if < 2 kept)
  // Whether the page trains on it: seconds ≥ min_seconds and at least min_utterances kept.
  bool enough = false;
  double clock_drift = std::numeric_limits<double>::quiet_NaN();  // see above; NaN: not measured
  // Whether the page trains on it as far as the clocks go: |clock_drift| ≤ max_clock_drift or
  // not measured.
  bool in_sync = true;
  // What the correction did (see above): whether the take was put on the camera's clock, in
  // how many linear pieces, and the largest move of the audio against its own clock at a
  // press, |L − a| (s; how far out of step the sound would have been).
  bool clock_corrected = false;
  int clock_pieces = 0;
  double clock_shift_s = 0;
};

// Fails naming the field: marks not [T, 60] or rows ≠ times, times not strictly increasing
// or not finite within 1e9 s (as every time below), a sentence with end < start or a non-finite time (its wall times: both NaN,
// or finite with end ≥ start, and on all sentences or none), duplicate or empty ids, a
// sample rate not positive, non-finite samples; and what the core's resampling and front end
// report; presses whose audio times fall as their wall times rise (beyond drift_tolerance_s).
Result<TakeCorpus> take_to_corpus(const Take& take, const TakeOptions& options = {});

}  // namespace avhmm
