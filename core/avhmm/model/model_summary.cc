// The model's summary for `avhmm info` and the wasm handle (see model_summary.h). It reuses
// the sections' own writers for the options and provenance, so names match the file.
#include "avhmm/model/model_summary.h"

#include <cmath>

#include "avhmm/model/sections.h"

namespace avhmm {

nlohmann::json model_summary(const Model& model) {
  using Json = nlohmann::json;
  model_sections::BlobWriter scratch;  // the frontend writer's arrays; discarded
  const Json frontend = model_sections::write_frontend(model, scratch);
  const GmmHmm& hmm = model.av.hmm;
  Json s = Json::object();
  s["format_version"] = model_format_version(model);
  s["states"] = hmm.num_states();
  s["mixtures"] = hmm.num_mixtures();
  s["covariance"] = hmm.covariance_type == CovarianceType::kFull ? "full" : "diagonal";
  s["dim"] = hmm.dim();
  s["audio_dim"] = model.av.audio_dim;
  s["visual_dim"] = model.av.visual_dim();
  s["visual_deltas"] = model.av.visual_deltas;
  s["context"] = frontend["context"];  // tc, or {"past", "future"}, as in the file
  s["context_past"] = model.context.past;
  s["context_future"] = model.context.future;
  s["lag_frames"] = model.inversion.lag_frames ? Json(*model.inversion.lag_frames) : Json(nullptr);
  s["smoothing_sigma_frames"] = model.inversion.smoothing_sigma_frames;
  s["cepstra"] = frontend["cepstra"];
  s["mfcc"] = frontend["mfcc"];
  s["normalization"] = !model.normalization ? "none"
                       : model.normalization->dim() == frontend["cepstra"].get<int>() ? "mfcc"
                                                                                       : "stacked";
  if (model.normalization && model.normalization->adaptive()) {
    const FeatureNormalization& n = *model.normalization;
    s["normalization_adapt"] = {{"prior_s", n.adapt_prior_frames / model.mfcc.frame_rate_hz},
                                {"time_constant_s", n.adapt_time_constant_frames / model.mfcc.frame_rate_hz},
                                {"variance", n.adapt_variance}};
  }
  s["projection_dim"] = model.projection ? Json(model.projection->output_dim()) : Json(nullptr);
  s["feature_mapping_components"] = model.mapping ? Json(model.mapping->components()) : Json(nullptr);
  const Json visual = model_sections::write_visual(model.basis, scratch);
  s["basis"] = {{"marks", model.basis.marks.num_marks()},
                {"mark_dim", model.basis.marks.dim},
                {"components", model.basis.num_components()},
                {"head_motion", visual["head"]["motion"]},
                {"mark_names", model.basis.marks.names}};
  if (model.fap) {
    const auto length = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
    s["fap_mapping"] = {{"feature_points", model.fap->points.size()},
                        {"faps", model.fap->faps},
                        {"mns0", length(model.fap->fapu.mns0)},
                        {"mw0", length(model.fap->fapu.mw0)}};
  } else {
    s["fap_mapping"] = nullptr;
  }
  s["provenance"] = model_sections::write_provenance(model.provenance);
  return s;
}

}  // namespace avhmm
