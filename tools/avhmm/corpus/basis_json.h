// The VisualBasis as a small standalone JSON document (basis.json, written by `avhmm
// basis`, read by `avhmm project`). The model file embeds the same content in its
// "visual" section; this is the one place that converts a basis to and from plain JSON.
//   {"format": "avhmm-visual-basis", "version": 1,
//    "mark_names": [P], "mark_dim": 2|3, "num_components": K,
//    "neutral": [P·dim], "components": [K][P·dim]   (row k = u_k, coordinate-major),
//    "head": {"motion": "none"|"translation"|"rigid"|"similarity", "marks": [R indices],
//             "positions": [R][dim]},
//    "build": {...}}                                  (informative: how it was made)
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm::corpus {

nlohmann::json basis_to_json(const VisualBasis& basis);
// `name` prefixes error messages (the path). The result passes validate_visual_basis.
Result<VisualBasis> basis_from_json(const nlohmann::json& json, const std::string& name);

Status write_basis(const std::string& path, const VisualBasis& basis, const nlohmann::json& build_info);
Result<VisualBasis> read_basis(const std::string& path);

}  // namespace avhmm::corpus
