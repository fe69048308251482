#include "avhmm/augment/parallel_features.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "avhmm/common/random.h"
#include "avhmm/frontend/bandlimited_resampling.h"
#include "avhmm/pipeline/audio_features.h"

namespace avhmm {
namespace {

Result<Eigen::MatrixXd> features(const std::vector<float>& x, double rate, const MfccOptions& mfcc,
                                 const FeatureNormalization* normalization) {
  Eigen::MatrixXd frames;
  AVHMM_ASSIGN(frames, mfcc_at_rate(x.data(), x.size(), rate, mfcc));
  if (normalization) AVHMM_RETURN_IF_ERROR(apply_normalization(*normalization, frames));
  return frames;
}

}  // namespace

Result<ParallelFeatures> parallel_features(const std::vector<std::vector<float>>& speech, double sample_rate_hz,
                                           const MfccOptions& mfcc, const FeatureNormalization* normalization,
                                           const ParallelFeatureOptions& options, const VoiceBank* voices,
                                           const std::function<void(int, int)>& progress) {
  if (speech.empty()) return Status::Error("parallel features: no utterances");
  if (options.conditions.empty() && !options.include_clean)
    return Status::Error("parallel features: no conditions and the clean frames left out, expected something to pair");
  if (needs_voices(options.conditions) && (!voices || voices->empty()))
    return Status::Error("parallel features: babble needs a voice bank");
  ParallelFeatures out;
  Random random(options.seed);
  for (size_t i = 0; i < speech.size(); ++i) {
    const std::string name = "utterance " + std::to_string(i);
    auto clean = features(speech[i], sample_rate_hz, mfcc, normalization);
    if (!clean.ok()) return Status::Error("parallel features, " + name + ": " + clean.message());
    for (const ConditionRange& range : options.conditions) {
      const AcousticCondition condition = draw_condition(range, random.uniform());
      auto degraded = apply_condition(speech[i], sample_rate_hz, condition, random.below(1ull << 62), voices);
      if (!degraded.ok()) return Status::Error("parallel features, " + name + ": " + degraded.message());
      auto noisy = features(*degraded, sample_rate_hz, mfcc, normalization);
      if (!noisy.ok()) return Status::Error("parallel features, " + name + ": " + noisy.message());
      if (noisy->rows() != clean->rows())
        return Status::Error("parallel features, " + name + ": " + condition_name(condition) + " gave " +
                             std::to_string(noisy->rows()) + " frames, the clean signal " +
                             std::to_string(clean->rows()));
      out.noisy.push_back(std::move(*noisy));
      out.clean.push_back(*clean);
    }
    for (double rate : options.resampled_hz) {
      if (!(rate >= 4000 && rate <= sample_rate_hz))
        return Status::Error("parallel features: resampled rate " + std::to_string(rate) + " Hz, expected 4000.." +
                             std::to_string(sample_rate_hz) + " (the speech's rate)");
      const double step = sample_rate_hz / rate;
      std::vector<double> positions(static_cast<size_t>(speech[i].size() / step));
      for (size_t k = 0; k < positions.size(); ++k) positions[k] = k * step;
      auto low = resample_bandlimited(speech[i].data(), speech[i].size(), positions, 0.95 / step);
      if (!low.ok()) return Status::Error("parallel features, " + name + ": " + low.message());
      auto noisy = features(*low, rate, mfcc, normalization);
      if (!noisy.ok()) return Status::Error("parallel features, " + name + " at " + std::to_string(rate) + " Hz: " + noisy.message());
      const Eigen::Index rows = std::min(noisy->rows(), clean->rows());
      if (std::abs(noisy->rows() - clean->rows()) > 2)
        return Status::Error("parallel features, " + name + ": " + std::to_string(noisy->rows()) + " frames at " +
                             std::to_string(rate) + " Hz, " + std::to_string(clean->rows()) + " at the speech's rate");
      out.noisy.push_back(noisy->topRows(rows));
      out.clean.push_back(clean->topRows(rows));
    }
    if (options.include_clean) {
      out.noisy.push_back(*clean);
      out.clean.push_back(std::move(*clean));
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(speech.size()));
  }
  return out;
}

}  // namespace avhmm
