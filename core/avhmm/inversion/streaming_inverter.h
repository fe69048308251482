// HMM inversion for live audio: stacked audio frames in, visual frames out after a fixed
// lag of L frames, with bounded memory and work per frame.
//
// Fixed-lag smoothing over a sliding window: when frame t arrives, frame t − L is decided by
// EM (invert_window) over frames [s, t], s = max(0, t − L − H) (H frames of history), warm
// started from the previous window's estimates. Frames that leave the window are folded into
// the state prior at s by the forward recursion on their final estimates, so the window
// always sees the whole past through that prior.
//
// A model with visual deltas runs MLPG over the window (inversion/trajectory.h). Its newest
// frame's successor has not arrived, so that frame's deltas are unknown: it counts by the
// density of its track block alone (open end), not by deltas the window's edge would fake.
//
// With L ≥ the utterance length nothing is decided before finish(), which then runs batch
// inversion (compute_audio_terms and invert_batch, same options) on the audio frames it
// kept: the result equals the batch one bit for bit.
#pragma once

#include <deque>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/invert_batch.h"

namespace avhmm {

struct StreamingInversionOptions {
  // L: output delay in frames. On GRID (25 fps, N=4 M=2 full, tc=5) pooled ACC moved by
  // < 0.001 between L = 0 and L = T (docs/accuracy.md, "Streaming"): the 121-dimensional audio decides
  // the posteriors almost alone, so a short lag suffices; 2 frames keep a margin for state
  // changes at little latency (tc dominates it).
  int lag_frames = 2;
  // H: decided frames kept in the window as context. 10 and 30 gave the same GRID ACC
  // (docs/accuracy.md, "Streaming"); each frame of H costs EM work on every new frame.
  int history_frames = 10;
  // EM options for every window (init applies to batch-equivalent runs). Warm-started
  // windows move little, so 5 iterations suffice (GRID: same ACC as 30 to 4 decimals).
  InversionOptions em = streaming_em_defaults();

  static InversionOptions streaming_em_defaults() {
    InversionOptions options;
    options.max_iterations = 5;
    return options;
  }
};

class StreamingInverter {
 public:
  static Result<StreamingInverter> Create(ConditionalModel model, const StreamingInversionOptions& options);

  // One stacked, normalised audio frame o_at [Da].
  Status accept(const Eigen::Ref<const Eigen::VectorXd>& audio_frame);
  // End of the utterance: decides every remaining frame.
  Status finish();
  // Decided frames not yet taken, oldest first; each [K].
  int frames_ready() const { return static_cast<int>(ready_.size()); }
  Eigen::VectorXd take_frame();
  // Forgets everything, ready for a new utterance (keeps the model and options).
  void reset();

  int lag_frames() const { return options_.lag_frames; }
  int frames_accepted() const { return frames_accepted_; }
  const ConditionalModel& model() const { return model_; }

 private:
  StreamingInverter(ConditionalModel model, const StreamingInversionOptions& options)
      : model_(std::move(model)), options_(options) {}
  // EM over the window, then emit frames up to through_frame; open_end unless the window
  // ends the utterance (finish).
  Status decide(int through_frame, bool open_end);
  void drop_oldest();                // fold the window's first frame into the prior
  void reserve_frame();              // room for one more window frame

  ConditionalModel model_;
  StreamingInversionOptions options_;
  // The window's frames [window_start_, frames_accepted_) are columns [0, window_size_) of
  // these buffers; they grow to H + L + 2 columns and are then reused.
  Eigen::MatrixXd window_audio_;   // the stacked audio frames o_at [Da, capacity]
  AudioTerms window_terms_;        // [N*M, capacity] and [N*M*K, capacity]
  Eigen::MatrixXd window_visual_;  // current estimates of the track [K, capacity]
  int window_size_ = 0;
  Eigen::VectorXd prior_;          // state distribution at window_start_
  int window_start_ = 0;
  int frames_accepted_ = 0;
  int frames_emitted_ = 0;
  std::deque<Eigen::VectorXd> ready_;
  EmScratch em_scratch_;
  Expectation frame_expectation_;  // one-frame E-steps: warm starts and dropped frames
  Eigen::VectorXd frame_observation_;  // a warm start's MMSE observation [D]
};

}  // namespace avhmm
