// The live lip-sync engine: audio samples at the input's own rate in, per video frame the
// visual parameters o'_vt, the marks f_0 + U o'_vt and the FAPs out, after a fixed latency.
// What the browser runs on microphone blocks and `avhmm invert --streaming` runs on files,
// so both give the same numbers.
//
//   samples → AudioObservationStream (MFCC, normalisation, t−P..t+F) → StreamingInverter (lag L)
//           → marks (visual basis) → FAPs (the model's mapping, when it has one)
//
// Latency: frame t is out once the audio reaches (t + L + F + W/2/hop) frame periods, so
// latency_frames() = L + F + half the MFCC window, in frames of the model's frame rate (F =
// the context's future frames: tc for a symmetric one; the past frames cost no latency).
#pragma once

#include <deque>
#include <optional>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_values.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "avhmm/model/model.h"
#include "avhmm/pipeline/audio_features.h"

namespace avhmm {

struct LipSyncEngineOptions {
  StreamingInversionOptions inversion;  // lag L, history H, EM options
  bool compute_faps = true;             // when the model has a FAP mapping

  // The defaults for a model: the core's, with the lag, history, EM iterations and smoothing
  // the model asks for (its "inversion" section; a live model trained for low latency asks
  // for L = 0). Callers start from these and apply what their user set explicitly.
  static LipSyncEngineOptions ForModel(const Model& model);
};

// Batch inversion options for a model: the core's defaults with the model's smoothing.
InversionOptions batch_inversion_options(const Model& model);

// The algorithmic latency of streaming `model` at lag L, in frames of its frame rate:
// L + F + half the MFCC window (what LipSyncEngine::latency_frames() reports, there with the
// window rounded at the input's rate), and in seconds.
double streaming_latency_frames(const Model& model, int lag_frames);
inline double streaming_latency_seconds(const Model& model, int lag_frames) {
  return streaming_latency_frames(model, lag_frames) / model.mfcc.frame_rate_hz;
}

struct LipSyncFrame {
  int64_t index = 0;         // video frame t (centred on t / frame_rate_hz seconds)
  double time_s = 0;
  Eigen::VectorXd visual;    // o'_vt [K]
  Eigen::VectorXd marks;     // f_0 + U o'_vt [P·dim], in the basis's head frame
  std::optional<FapValues> faps;
};

class LipSyncEngine {
 public:
  // input_sample_rate_hz: the rate of the samples push() gets (44.1/48 kHz microphones are
  // fine: the front end's band edges are in Hz).
  static Result<LipSyncEngine> Create(const Model& model, double input_sample_rate_hz,
                                      const LipSyncEngineOptions& options = {});

  // Mono samples, full scale ±1, any block size.
  Status push(const float* samples, size_t n);
  // End of the input: every remaining frame becomes ready.
  Status finish();
  void reset();

  size_t frames_ready() const { return ready_.size(); }
  // The fewest further input samples after which push() can make a frame ready (>= 1 while
  // the signal runs): the front end's next MFCC frame, since every frame comes out of one.
  // A live caller can wait for this many samples instead of waking for every audio block,
  // at no cost in latency (the page's worker and capture worklet do; web/engine_worker.js).
  int64_t samples_until_next_frame() const { return audio_.samples_to_next_frame(); }
  LipSyncFrame take_frame();

  double frame_rate_hz() const { return frame_rate_hz_; }
  double latency_frames() const;
  double latency_seconds() const { return latency_frames() / frame_rate_hz_; }
  int visual_dim() const { return basis_.num_components(); }
  bool has_faps() const { return fap_.has_value(); }

 private:
  LipSyncEngine(AudioObservationStream audio, StreamingInverter inverter, VisualBasis basis,
                std::optional<FapMapping> fap, double frame_rate_hz)
      : audio_(std::move(audio)), inverter_(std::move(inverter)), basis_(std::move(basis)), fap_(std::move(fap)),
        frame_rate_hz_(frame_rate_hz), observation_(audio_.dim()) {}
  Status drain();
  Status collect();

  AudioObservationStream audio_;
  StreamingInverter inverter_;
  VisualBasis basis_;
  std::optional<FapMapping> fap_;
  double frame_rate_hz_;
  Eigen::VectorXd observation_;  // scratch [Da]
  int64_t next_index_ = 0;
  std::deque<LipSyncFrame> ready_;
};

}  // namespace avhmm
