// MFCC computation at the video frame rate: the framing, one per-frame computer, and the
// two wrappers that share it (offline: a whole signal; streaming: blocks of any size).
//
// Framing (what every other part of avhmm relies on; see MfccFraming):
//   hop = sample_rate_hz / frame_rate_hz samples (may be fractional, 367.5 at 11025 Hz),
//   frame t is centred on t / frame_rate_hz seconds, i.e. on sample position t·hop, and its
//   W-sample window starts at s_t = ceil(t·hop − W/2) (window midpoint = nearest sample to
//   t·hop, ties to the earlier one). A signal of n samples gives
//     T = ceil(n · frame_rate_hz / sample_rate_hz) frames, t = 0..T−1
//   (every frame whose centre lies inside the signal). Samples outside [0, n) are zero, so
//   the first and last frames are zero-padded. Video frame t (marks row t, at t/frame_rate)
//   and audio frame t therefore describe the same instant, and a 60 s clip at 30 fps has
//   1800 of each.
//   Peers that start frame i at floor(i·hop) with W = 2·hop + 1 and hop a multiple of 0.5
//   (the shared peers at 11025 Hz: W = 736, hop = 367.5) compute exactly our frame i + 1.
//
// Per frame (HTK arithmetic): scale & dither → pre-emphasis → window → zero-padded real FFT
// (Eigen's FFT module, real_fft.h) → |X| × per-bin rate gain (1 at the reference rate, see
// MfccOptions) → |X| or |X|² → triangular mel filterbank → floor → ln → orthonormal
// DCT-II → lifter.
// Output row: [c0?, c1..c_num_ceps].
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/frontend/rate_doubler.h"
#include "avhmm/frontend/real_fft.h"

namespace avhmm {

// Where frames sit in the signal (see the file comment). Derived from validated options.
struct MfccFraming {
  double hop_samples = 0;  // sample_rate_hz / frame_rate_hz
  int window_length = 0;   // W, samples
  int fft_length = 0;

  // First sample of frame t's window: ceil(t·hop − W/2); negative near the start.
  int64_t first_sample(int64_t t) const;
  // T for a signal of num_samples samples: the number of t >= 0 with t·hop < num_samples.
  int64_t num_frames(int64_t num_samples) const;
};

Result<MfccFraming> make_framing(const MfccOptions& options);

// Turns input samples into the conditioned samples a frame is cut from: scale, dither and
// pre-emphasis (coefficient adapted to the rate, see MfccOptions). Stateful (previous sample, sample index) so that a signal fed in pieces
// gives the same values as fed whole; both wrappers use it.
class SampleConditioner {
 public:
  explicit SampleConditioner(const MfccOptions& options);
  // Conditions the next n samples of the signal into out[0..n).
  void process(const float* samples, size_t n, double* out);
  // Random access to the same values: conditioned sample i of a whole signal x [n], 0
  // outside [0, n). Bit-identical to what process() gives for sample i.
  double at(const float* x, size_t n, int64_t i) const;
  void reset();

 private:
  double scaled(float sample, uint64_t index) const;  // scale·x (+ dither of sample index)

  double scale_, preemphasis_, dither_;
  uint64_t seed_;
  double previous_ = 0.0;   // scaled + dithered x[n-1]; 0 before the signal
  uint64_t index_ = 0;      // absolute index of the next sample
};

// The per-frame computation: W conditioned samples → one MFCC vector. Owns its FFT plan
// and scratch buffers, so compute() does not allocate.
class MfccComputer {
 public:
  static Result<MfccComputer> Create(const MfccOptions& options);

  const MfccOptions& options() const { return options_; }
  const MfccFraming& framing() const { return framing_; }
  // C = num_ceps + (include_c0 ? 1 : 0).
  int num_coefficients() const { return static_cast<int>(dct_.rows()); }

  // frame: [W] conditioned samples (zeros where outside the signal); out: [C].
  void compute(const double* frame, double* out);

 private:
  MfccComputer() = default;

  MfccOptions options_;
  MfccFraming framing_;
  Eigen::VectorXd window_;              // [W]
  Eigen::VectorXd bin_gain_;            // [fft_length/2 + 1]: reference-rate pre-emphasis correction × rate scale
  // Filter j covers FFT bins filter_begin_[j] .. filter_begin_[j] + weights_[j].size() - 1.
  std::vector<int> filter_begin_;
  std::vector<Eigen::VectorXd> filter_weights_;
  Eigen::MatrixXd dct_;                 // [C, num_mel_bins], lifter folded in
  RealFft fft_{2};
  std::vector<double> fft_in_;          // [fft_length]
  Eigen::VectorXd magnitude_;           // [fft_length/2 + 1]
  int used_bins_ = 0;                   // bins 0 .. used_bins_ − 1 reach a filter (the rest stay 0)
  Eigen::VectorXd log_energy_;          // [num_mel_bins]
};

// Offline: MFCCs of a whole signal, [T, C] with T = framing.num_frames(n) (see the file
// comment). Each window is conditioned straight from the samples, so memory is O(W) besides
// the result. Fails on invalid options, an empty signal and NaN/Inf samples (naming the
// sample index).
// Band-limited input (accept_band_limited_input, a rate below twice high_freq_hz) is read at
// twice its rate (rate_doubler.h), here and in MfccStream alike.
Result<Eigen::MatrixXd> compute_mfcc(const float* samples, size_t n, const MfccOptions& options);

// True when `options` read their input at twice its rate (the case above).
bool reads_doubled_rate(const MfccOptions& options);

// Streaming: accept() blocks of any size, take frames as they become ready, finish() at the
// end of the signal. Gives bit-identical frames to compute_mfcc on the concatenated blocks.
// Frame t is ready once sample s_t + W − 1 has arrived (latency ≈ W/2 after its centre, one
// hop at the default window); finish() emits the zero-padded tail frames.
// No allocation per block once the ready-frame queue has grown to the caller's draining
// pattern (it holds every frame not yet popped).
class MfccStream {
 public:
  static Result<MfccStream> Create(const MfccOptions& options);

  // Fails, without consuming anything, on NaN/Inf (naming the absolute sample index) and
  // after finish().
  Status accept(const float* samples, size_t n);
  // End of the signal: emits the remaining frames, up to T = num_frames(samples_accepted()).
  // Fails when no sample was accepted (an empty signal has no frames).
  Status finish();
  // Starts a new signal (frame 0 again); keeps options and buffers.
  void reset();

  int num_coefficients() const { return computer_.num_coefficients(); }
  // Framing at the rate the filterbank reads: twice the input's when it is doubled
  // (band-limited input, rate_doubler.h); the ratio window / hop is the same either way.
  const MfccFraming& framing() const { return computer_.framing(); }
  int64_t samples_accepted() const { return input_accepted_; }  // input samples
  // The rate doubler's delay in frames (0 unless band-limited input is doubled).
  double doubler_delay_frames() const {
    return doubler_ ? doubler_->delay_input_samples() / (0.5 * computer_.framing().hop_samples) : 0.0;
  }
  bool finished() const { return finished_; }
  // How many more samples accept() needs before the next frame's window is complete (>= 1
  // while the signal runs, 0 after finish()): a live caller can sleep until then, since no
  // frame can come out earlier.
  int64_t samples_to_next_frame() const;

  // Ready frames, oldest first: frame(i) is frame number first_ready_frame() + i, [C].
  size_t frames_ready() const { return ready_count_; }
  int64_t first_ready_frame() const { return next_frame_ - static_cast<int64_t>(ready_count_); }
  Eigen::Map<const Eigen::VectorXd> frame(size_t i) const;
  // Drops the k oldest ready frames (k <= frames_ready()).
  void pop_frames(size_t k);
  // Copies the oldest ready frame into out [C] and drops it; false when none is ready.
  bool pop_frame(Eigen::Ref<Eigen::VectorXd> out);

 private:
  MfccStream(MfccComputer computer, std::optional<RateDoubler> doubler);
  void take(const float* samples, size_t n);  // at the computer's rate
  void emit_ready_frames(bool at_end);
  void compute_frame(int64_t t, bool at_end);

  MfccComputer computer_;
  SampleConditioner conditioner_;
  // Conditioned samples [buffer_first_, buffer_first_ + buffer_size_) of the signal.
  std::vector<double> buffer_;
  int64_t buffer_first_ = 0;
  size_t buffer_size_ = 0;
  std::vector<double> frame_scratch_;  // [W]
  // Ready frames: ready_[(ready_head_ + i) · C ...] for i < ready_count_.
  std::vector<double> ready_;
  size_t ready_head_ = 0, ready_count_ = 0;
  int64_t next_frame_ = 0;             // next frame number to compute
  int64_t samples_accepted_ = 0;       // at the computer's rate
  int64_t input_accepted_ = 0;
  std::optional<RateDoubler> doubler_;  // band-limited input read at twice its rate
  std::vector<float> doubled_;          // scratch
  bool finished_ = false;
};

}  // namespace avhmm
