// Offline lip sync: a whole recording in, per video frame the visual parameters, the marks
// and the FAPs out. The batch twin of LipSyncEngine, and the one implementation of the
// chain that wasm's invertBatch, `avhmm invert` and `avhmm eval` run:
//
//   samples → MFCC at the model's frame rate (mfcc_at_rate) → o_at (normalisation, context
//   t−P..t+F, projection: audio_observations) → inversion (batch or streaming) → f_0 + U o (the
//   visual basis) → FAPs (the model's mapping, when it has one)
//
// Shapes: T frames at model.mfcc.frame_rate_hz, frame t centred on t / rate seconds; visual
// [T, K], faces [T, P·dim], faps [T].
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_values.h"
#include "avhmm/inversion/baselines.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "avhmm/model/model.h"

namespace avhmm {

struct OfflineLipSyncOptions {
  InversionMethod method = InversionMethod::kHmmi;
  InversionOptions em;               // batch inversion (ForModel: with the model's smoothing)
  bool streaming = false;            // run the fixed-lag streaming inverter instead (hmmi only)
  StreamingInversionOptions stream;  // its lag, history and own EM options
  bool compute_faps = true;          // when the model has a FAP mapping

  // The defaults for a model: batch EM with the model's smoothing, and the streaming
  // options the live engine would take (LipSyncEngineOptions::ForModel).
  static OfflineLipSyncOptions ForModel(const Model& model);
};

struct OfflineLipSyncFrames {
  double frame_rate_hz = 0;
  Eigen::MatrixXd visual;                      // o'_vt [T, K]
  Eigen::MatrixXd faces;                       // f_0 + U o'_vt [T, P·dim], in the basis's head frame
  std::vector<FapValues> faps;                 // [T]; empty without a mapping or compute_faps
};

// Mono samples at any rate (full scale ±1) → every frame. Fails naming the step and, for
// the FAPs, the frame.
Result<OfflineLipSyncFrames> lip_sync_offline(const Model& model, const float* samples, size_t n,
                                              double sample_rate_hz, const OfflineLipSyncOptions& options);

// The same from MFCC frames [T, C] already computed with the model's options (a corpus's,
// as evaluation has them); `conditional` = make_conditional_model(model.av), made once.
Result<OfflineLipSyncFrames> lip_sync_offline(const Model& model, const ConditionalModel& conditional,
                                              const Eigen::MatrixXd& mfcc, const OfflineLipSyncOptions& options);

}  // namespace avhmm
