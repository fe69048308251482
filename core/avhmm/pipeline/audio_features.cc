#include "avhmm/pipeline/audio_features.h"

#include <string>

namespace avhmm {

Result<Eigen::MatrixXd> mfcc_at_rate(const float* samples, size_t n, double sample_rate_hz, MfccOptions options) {
  options.sample_rate_hz = sample_rate_hz;
  options.accept_band_limited_input = true;  // a model's front end takes 8 kHz audio (mfcc_options.h)
  return compute_mfcc(samples, n, options);
}

Result<Eigen::MatrixXd> audio_observations(Eigen::MatrixXd mfcc, const FeatureNormalization* normalization,
                                           ContextWindow context, const FeatureProjection* projection,
                                           const FeatureMapping* mapping) {
  if (normalization) {
    if (normalization->dim() != mfcc.cols()) {
      return Status::Error("audio features: normalisation has " + std::to_string(normalization->dim()) +
                           " dimensions, the MFCC frames " + std::to_string(mfcc.cols()));
    }
    AVHMM_RETURN_IF_ERROR(apply_normalization(*normalization, mfcc));
  }
  if (mapping) AVHMM_RETURN_IF_ERROR(apply_feature_mapping(*mapping, mfcc));
  auto stacked = stack_context(mfcc, context);
  if (!stacked.ok() || !projection) return stacked;
  return apply_projection(*projection, *stacked);
}

Result<AudioObservationStream> AudioObservationStream::Create(MfccOptions options, double sample_rate_hz,
                                                              std::optional<FeatureNormalization> normalization,
                                                              ContextWindow context, std::optional<FeatureProjection> projection,
                                                              std::optional<FeatureMapping> mapping) {
  options.sample_rate_hz = sample_rate_hz;
  options.accept_band_limited_input = true;
  auto mfcc = MfccStream::Create(options);
  if (!mfcc.ok()) return mfcc.status();
  std::optional<RunningNormalizer> normalizer;
  if (normalization) {
    if (normalization->dim() != mfcc->num_coefficients()) {
      return Status::Error("audio features: normalisation has " + std::to_string(normalization->dim()) +
                           " dimensions, the MFCC frames " + std::to_string(mfcc->num_coefficients()));
    }
    auto created = RunningNormalizer::Create(*normalization);
    if (!created.ok()) return created.status();
    normalizer = std::move(created).value();
  }
  auto stacker = ContextStream::Create(mfcc->num_coefficients(), context);
  if (!stacker.ok()) return stacker.status();
  if (projection) {
    AVHMM_RETURN_IF_ERROR(validate(*projection));
    if (projection->input_dim() != stacker->output_dim())
      return Status::Error("audio features: the projection takes " + std::to_string(projection->input_dim()) +
                           "-dimensional frames, the stacked frames have " + std::to_string(stacker->output_dim()));
  }
  if (mapping) {
    AVHMM_RETURN_IF_ERROR(validate(*mapping));
    if (mapping->dim() != mfcc->num_coefficients())
      return Status::Error("audio features: the feature mapping takes " + std::to_string(mapping->dim()) +
                           "-dimensional frames, the MFCC frames have " + std::to_string(mfcc->num_coefficients()));
  }
  return AudioObservationStream(std::move(mfcc).value(), std::move(stacker).value(), std::move(normalizer),
                                std::move(projection), std::move(mapping));
}

Status AudioObservationStream::drain_mfcc() {
  while (mfcc_.pop_frame(frame_)) {
    if (normalizer_) AVHMM_RETURN_IF_ERROR(normalizer_->apply(frame_));
    if (mapping_) map_frame(*mapping_, mapping_log_norms_, frame_, mapping_scratch_);
    AVHMM_RETURN_IF_ERROR(context_.push(frame_));
  }
  return Status::Ok();
}

Status AudioObservationStream::push(const float* samples, size_t n) {
  AVHMM_RETURN_IF_ERROR(mfcc_.accept(samples, n));
  return drain_mfcc();
}

Status AudioObservationStream::finish() {
  AVHMM_RETURN_IF_ERROR(mfcc_.finish());
  AVHMM_RETURN_IF_ERROR(drain_mfcc());
  return context_.finish();
}

void AudioObservationStream::reset() {
  mfcc_.reset();
  context_.reset();
  if (normalizer_) normalizer_->reset();
}

bool AudioObservationStream::pop(Eigen::Ref<Eigen::VectorXd> out) {
  if (!projection_) return context_.pop(out);
  if (!context_.pop(stacked_)) return false;
  project_frame(*projection_, stacked_, centred_, out);  // as apply_projection does per row
  return true;
}

double AudioObservationStream::lookahead_frames() const {
  // Frame t can be computed once sample s_t + W − 1 has arrived, about W/2 after its centre.
  const MfccFraming& framing = mfcc_.framing();
  return context_.lookahead_frames() + 0.5 * framing.window_length / framing.hop_samples + mfcc_.doubler_delay_frames();
}

}  // namespace avhmm
