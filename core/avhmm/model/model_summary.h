// What `avhmm info` prints and, in camelCase, the wasm model's info (wasm/bindings_model.cc):
// a model's sizes, options, basis, FAP mapping and provenance as one JSON object, built in
// one place so that the CLI and the browser report the same thing. Arrays are not included (see FORMAT.md for those).
#pragma once

#include <nlohmann/json.hpp>

#include "avhmm/model/model.h"

namespace avhmm {

// {"format_version", "states", "mixtures", "covariance", "dim", "audio_dim",
//  "visual_dim", "context" (tc or {"past", "future"}), "context_past", "context_future",
//  "lag_frames" (the streaming lag the model asks for, or null), "smoothing_sigma_frames" (0 = none), "cepstra", "mfcc": {...}, "normalization": "none" | "mfcc" |
//  "stacked", "basis": {"marks", "mark_dim", "components", "head_motion", "mark_names"},
//  "fap_mapping": null | {"feature_points", "faps", "mns0", "mw0"}, "provenance": {...}}
nlohmann::json model_summary(const Model& model);

}  // namespace avhmm
