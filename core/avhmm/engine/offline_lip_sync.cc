#include "avhmm/engine/offline_lip_sync.h"

#include <string>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/fap/fap_compute.h"
#include "avhmm/pipeline/audio_features.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

OfflineLipSyncOptions OfflineLipSyncOptions::ForModel(const Model& model) {
  OfflineLipSyncOptions out;
  out.em = batch_inversion_options(model);
  out.stream = LipSyncEngineOptions::ForModel(model).inversion;
  return out;
}

namespace {

// MFCC frames [T, C] → the visual track [T, K]: observations, then batch or streaming inversion.
Result<Eigen::MatrixXd> invert_mfcc(const Model& model, const ConditionalModel& conditional,
                                    const Eigen::MatrixXd& mfcc, const OfflineLipSyncOptions& options) {
  auto observations = audio_observations(mfcc, model.normalization ? &*model.normalization : nullptr, model.context,
                                         model.projection ? &*model.projection : nullptr,
                                         model.mapping ? &*model.mapping : nullptr);
  if (!observations.ok()) return observations.status();
  if (!options.streaming) {
    auto terms = compute_audio_terms(conditional, *observations);
    if (!terms.ok()) return terms.status();
    return estimate_visual(options.method, conditional, *terms, options.em);
  }
  if (options.method != InversionMethod::kHmmi) {
    return Status::Error(std::string("streaming is implemented for hmmi only, not ") + inversion_method_name(options.method));
  }
  auto inverter = StreamingInverter::Create(conditional, options.stream);
  if (!inverter.ok()) return inverter.status();
  Eigen::MatrixXd out(observations->rows(), conditional.track_dim());
  Eigen::Index taken = 0;
  for (Eigen::Index t = 0; t < observations->rows(); ++t) {
    AVHMM_RETURN_IF_ERROR(inverter->accept(observations->row(t).transpose()));
    while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
  }
  AVHMM_RETURN_IF_ERROR(inverter->finish());
  while (inverter->frames_ready() > 0) out.row(taken++) = inverter->take_frame().transpose();
  return out;
}

}  // namespace

Result<OfflineLipSyncFrames> lip_sync_offline(const Model& model, const ConditionalModel& conditional,
                                              const Eigen::MatrixXd& mfcc, const OfflineLipSyncOptions& options) {
  auto visual = invert_mfcc(model, conditional, mfcc, options);
  if (!visual.ok()) return visual.status();
  OfflineLipSyncFrames out;
  out.frame_rate_hz = model.mfcc.frame_rate_hz;
  out.visual = std::move(visual).value();
  out.faces = reconstruct_faces(model.basis, out.visual);
  if (options.compute_faps && model.fap) {
    out.faps.reserve(static_cast<size_t>(out.faces.rows()));
    for (Eigen::Index t = 0; t < out.faces.rows(); ++t) {
      auto f = compute_faps(*model.fap, out.faces.row(t).transpose());
      if (!f.ok()) return Status::Error("frame " + std::to_string(t) + ": " + f.message());
      out.faps.push_back(std::move(f).value());
    }
  }
  return out;
}

Result<OfflineLipSyncFrames> lip_sync_offline(const Model& model, const float* samples, size_t n,
                                              double sample_rate_hz, const OfflineLipSyncOptions& options) {
  auto mfcc = mfcc_at_rate(samples, n, sample_rate_hz, model.mfcc);
  if (!mfcc.ok()) return mfcc.status();
  auto conditional = make_conditional_model(model.av);
  if (!conditional.ok()) return conditional.status();
  return lip_sync_offline(model, *conditional, *mfcc, options);
}

}  // namespace avhmm
