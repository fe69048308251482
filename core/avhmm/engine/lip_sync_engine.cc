#include "avhmm/engine/lip_sync_engine.h"

#include <cassert>
#include <string>

#include "avhmm/fap/fap_compute.h"

namespace avhmm {

Result<LipSyncEngine> LipSyncEngine::Create(const Model& model, double input_sample_rate_hz,
                                            const LipSyncEngineOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate_model(model));
  auto audio = AudioObservationStream::Create(model.mfcc, input_sample_rate_hz, model.normalization, model.context,
                                              model.projection, model.mapping);
  if (!audio.ok()) return audio.status();
  if (audio->dim() != model.av.audio_dim) {
    return Status::Error("engine: the front end gives " + std::to_string(audio->dim()) +
                         "-dimensional audio frames, the model's HMM expects " + std::to_string(model.av.audio_dim));
  }
  auto conditional = make_conditional_model(model.av);
  if (!conditional.ok()) return conditional.status();
  auto inverter = StreamingInverter::Create(std::move(conditional).value(), options.inversion);
  if (!inverter.ok()) return inverter.status();
  std::optional<FapMapping> fap;
  if (options.compute_faps && model.fap) fap = model.fap;
  return LipSyncEngine(std::move(audio).value(), std::move(inverter).value(), model.basis, std::move(fap),
                       model.mfcc.frame_rate_hz);
}

LipSyncEngineOptions LipSyncEngineOptions::ForModel(const Model& model) {
  LipSyncEngineOptions options;
  if (model.inversion.lag_frames) options.inversion.lag_frames = *model.inversion.lag_frames;
  if (model.inversion.history_frames) options.inversion.history_frames = *model.inversion.history_frames;
  if (model.inversion.iterations) options.inversion.em.max_iterations = *model.inversion.iterations;
  options.inversion.em.smoothing_sigma_frames = model.inversion.smoothing_sigma_frames;
  return options;
}

InversionOptions batch_inversion_options(const Model& model) {
  InversionOptions options;
  options.smoothing_sigma_frames = model.inversion.smoothing_sigma_frames;
  return options;
}

double streaming_latency_frames(const Model& model, int lag_frames) {
  // The front end's own framing at the model's rate (the window's rounding to samples, its
  // default of two hops); a model passed validation, so its options frame.
  const Result<MfccFraming> framing = make_framing(model.mfcc);
  assert(framing.ok());
  return lag_frames + model.context.future + 0.5 * framing->window_length / framing->hop_samples;
}

double LipSyncEngine::latency_frames() const { return inverter_.lag_frames() + audio_.lookahead_frames(); }

Status LipSyncEngine::push(const float* samples, size_t n) {
  AVHMM_RETURN_IF_ERROR(audio_.push(samples, n));
  return drain();
}

Status LipSyncEngine::finish() {
  AVHMM_RETURN_IF_ERROR(audio_.finish());
  AVHMM_RETURN_IF_ERROR(drain());
  AVHMM_RETURN_IF_ERROR(inverter_.finish());
  return collect();
}

void LipSyncEngine::reset() {
  audio_.reset();
  inverter_.reset();
  next_index_ = 0;
  ready_.clear();
}

Status LipSyncEngine::drain() {
  while (audio_.pop(observation_)) AVHMM_RETURN_IF_ERROR(inverter_.accept(observation_));
  return collect();
}

Status LipSyncEngine::collect() {
  while (inverter_.frames_ready() > 0) {
    LipSyncFrame frame;
    frame.index = next_index_++;
    frame.time_s = static_cast<double>(frame.index) / frame_rate_hz_;
    frame.visual = inverter_.take_frame();
    frame.marks = reconstruct_faces(basis_, frame.visual.transpose()).row(0).transpose();
    if (fap_) {
      auto faps = compute_faps(*fap_, frame.marks);
      if (!faps.ok()) return Status::Error("engine: frame " + std::to_string(frame.index) + ": " + faps.message());
      frame.faps = *faps;
    }
    ready_.push_back(std::move(frame));
  }
  return Status::Ok();
}

LipSyncFrame LipSyncEngine::take_frame() {
  assert(!ready_.empty());
  LipSyncFrame frame = std::move(ready_.front());
  ready_.pop_front();
  return frame;
}

}  // namespace avhmm
