// The FapMapping's JSON form: the "fap_mapping" section of the model file
// (models/FORMAT.md) and the CLI's mapping files. Small enough to live in the JSON itself
// (no blob arrays). Missing coordinates (axes the corpus lacks, FAPUs it cannot measure)
// are JSON null.
//
//   {"mark_names": ["lcorner_R", …], "dim": 2,
//    "axes": {"source": [0, 1, -1], "sign": [1, -1, 1]},
//    "feature_points": [{"fp": "8.3", "mark": "lcorner_L"}, …],
//    "neutral": [[x, y, null], …],                       // [F, 3], MPEG-4 frame
//    "fapu": {"mns0": 14.6, "mns0_source": "mns0_per_mw0", "mw0": 36.5, "mw0_source": "measured",
//             "es0": null, "es0_source": "missing", …},
//    "faps": [3, 4, 5, …]}                               // informative; recomputed on read
//
// Reading never throws or aborts (the core is built with -fno-exceptions): every field is
// type-checked and a bad one is named, e.g. "fap_mapping.feature_points[2].mark is missing".
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_mapping.h"

namespace avhmm {

nlohmann::json fap_mapping_to_json(const FapMapping& mapping);

// `path` names the section in messages ("fap_mapping"). The result passes validate_fap_mapping.
Result<FapMapping> fap_mapping_from_json(const nlohmann::json& section, std::string_view path);

}  // namespace avhmm
