// The avhmm model: everything the synthesiser needs to turn audio into visual parameters,
// as one value, and its file form (models/FORMAT.md): a JSON document plus a binary blob of
// float64 arrays. Loading works from bytes (native and wasm alike) and validates
// everything; an invalid input yields an error naming the field, never a crash.
//
//   Result<Model> model = load_model(json_text, blob_bytes);
//   Result<SerializedModel> file = serialize_model(*model);   // file->json, file->blob
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <optional>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_mapping.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/feature_mapping.h"
#include "avhmm/frontend/feature_projection.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/frontend/normalization.h"
#include "avhmm/hmm/gmm_hmm.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

// How and from what a model was made. Filled in by the tool that trains or adapts it.
struct Provenance {
  std::string corpus;                 // what it was trained on (a path or corpus name)
  std::uint64_t seed = 0;             // the training seed (deterministic for a seed)
  int iterations = 0;                 // Baum-Welch iterations run
  double final_log_likelihood = 0;    // total log P(O | λ) over the training corpus, nats
  std::string tool_version;           // e.g. "avhmm 0.1.0"
  std::string date;                   // ISO 8601 UTC, e.g. "2026-12-12T23:00:00Z"
  std::string notice;                 // attribution and licence of the training data ("" = none)
};

// The largest streaming lag a model may ask for (frames; 4 s at 25 fps).
inline constexpr int kMaxModelLagFrames = 100;

// How a model is meant to be inverted, chosen with it (the "inversion" section). Unset
// fields leave the choice to the engine's defaults (StreamingInversionOptions).
struct InversionDefaults {
  // L for streaming: a live model trained for low latency asks for 0, so whatever runs it
  // (page, JS API, `avhmm eval/invert --streaming`) gets the latency it was measured at.
  std::optional<int> lag_frames;
  // H and the EM iterations per window for streaming. At L = 0 the window's history did not
  // change the live model's estimate (GRID held out: H 0..10 same ACC) and one iteration gave
  // what five did, at a quarter of the engine's inversion cost.
  std::optional<int> history_frames;
  std::optional<int> iterations;
  // σ (frames) of the Gaussian smoothing of the estimated track, batch and streaming
  // (inversion/visual_smoothing.h); 0 = none.
  double smoothing_sigma_frames = 0;
};

// Dimensions agree across the parts: av.audio_dim = (num_ceps + include_c0)·(P + F + 1),
// or the projection's Dp when there is one (its input is that stacked dimension),
// av.visual_dim() = basis K, normalisation (when present) of MFCC frames or stacked frames.
struct Model {
  MfccOptions mfcc;  // audio → a_t
  ContextWindow context = ContextWindow::symmetric(5);  // o_at stacks the frames t−P .. t+F
  std::optional<FeatureNormalization> normalization;  // applied to features before the HMM
  std::optional<FeatureProjection> projection;        // applied after stacking (frontend/feature_projection.h)
  // Noisy → clean, on the normalised MFCC frames before stacking (frontend/feature_mapping.h).
  std::optional<FeatureMapping> mapping;
  VisualBasis basis;  // o_vt ↔ marks: f = f_0 + U o_vt
  std::optional<FapMapping> fap;  // marks ↔ MPEG-4 feature points, when the corpus has them
  AvHmm av;           // the joint audio-visual HMM, o_t = [o_at; o_vt]
  InversionDefaults inversion;
  Provenance provenance;
};

// The file form of a model: JSON text (UTF-8) and the blob its accessors point into.
struct SerializedModel {
  std::string json;
  std::string blob;
};

// The format versions this build reads, kOldestModelFormatVersion .. kModelFormatVersion.
// Version 2 adds hmm.visual_deltas (a visual block [o_v; Δo_v …], a changed meaning of
// hmm.visual_dim); a model without deltas is still written as version 1, byte for byte the
// file it was, so builds that read only version 1 keep loading it.
// Version 3 adds the optional feature_mapping section.
inline constexpr int kModelFormatVersion = 3;
inline constexpr int kOldestModelFormatVersion = 1;
// The version serialize_model writes for `model`: the oldest that can hold it.
int model_format_version(const Model& model);

// Parses and validates a model file. The error names the field and what was expected,
// e.g. "hmm.transition row 2 sums to 0.93, expected 1" or
// "blob is 1200 bytes, hmm.means needs bytes 800..1600".
Result<Model> load_model(std::string_view json, std::string_view blob);

// Encodes a model. Fails (naming the field) when the model would not load back, so no
// unreadable file is ever written. load_model(serialize_model(m)) == m bit for bit.
Result<SerializedModel> serialize_model(const Model& model);

// Checks a model exactly as load_model checks a file (dimensions consistent across
// sections, probabilities, positive-definite covariances, finiteness).
Status validate_model(const Model& model);

}  // namespace avhmm
