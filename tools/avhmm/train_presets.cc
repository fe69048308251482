// The table of `avhmm train --preset` recipes (train_presets.h). Figures: docs/accuracy.md.
#include "train_presets.h"

namespace avhmm::cli {

const std::vector<TrainPreset>& train_presets() {
  // The shipped default's recipe, as tools/make_model.sh trains models/default (the split,
  // --part train --every 5, and the notice are not part of a recipe).
  static const std::vector<TrainPresetFlag> shipped = {
      {"--states", "8"},        {"--mixtures", "2"},      {"--covariance", "full"},      {"--context", "3"},
      {"--components", "2"},    {"--c0", ""},             {"--adapt-seconds", "2"},      {"--smoothing", "1"},
      {"--augment-warp", "0.9,1.1"}, {"--seed", "3"},     {"--iterations", "20"},        {"--kernel", "portable"},
  };
  // issue 20's bar (docs/accuracy.md): shipped with Δo_v in the AV-HMM, N=10 M=3; seed 2 of
  // three, chosen by EMA r as shipped's seed 3 was (ACC >= 0.78 on all three seeds).
  static const std::vector<TrainPresetFlag> best = [] {
    std::vector<TrainPresetFlag> flags = shipped;
    for (TrainPresetFlag& flag : flags) {
      if (flag.name == "--states") flag.value = "10";
      if (flag.name == "--mixtures") flag.value = "3";
      if (flag.name == "--seed") flag.value = "2";
    }
    flags.push_back({"--visual-deltas", "1"});
    return flags;
  }();
  static const std::vector<TrainPreset> presets = {
      {"paper-full",
       "the paper's full-covariance configuration: N=4 M=2 full, tc=5, K=2, global MFCC normalisation "
       "(GRID s1 held out: ACC 0.739)",
       {{"--states", "4"}, {"--mixtures", "2"}, {"--covariance", "full"}, {"--context", "5"}, {"--components", "2"},
        {"--iterations", "20"}}},
      {"paper-diagonal",
       "the paper's diagonal-covariance configuration: N=19 M=3 diagonal, tc=5, K=2, global MFCC normalisation "
       "(GRID s1 held out: ACC 0.652)",
       {{"--states", "19"}, {"--mixtures", "3"}, {"--covariance", "diagonal"}, {"--context", "5"}, {"--components", "2"},
        {"--iterations", "20"}}},
      {"shipped",
       "models/default's recipe (tools/make_model.sh): N=8 M=2 full, tc=3, c0, adaptive CMVN 2 s, smoothing 1 frame, "
       "warped copies 0.9/1.1, seed 3 (GRID s1 held out: ACC 0.7655; EMA voices r 0.598)",
       shipped},
      {"best",
       "the best measured recipe (docs/accuracy.md, \"Presets and ablation\"): the shipped one with visual "
       "dynamics [o_v; delta o_v] and trajectory (MLPG) inversion, N=10 M=3, seed 2 (GRID s1 held out: ACC 0.7814, "
       "AMSE 0.391; 2nd split ACC 0.8014; EMA voices r 0.614)",
       best},
  };
  return presets;
}

const TrainPreset* find_train_preset(const std::string& name) {
  for (const TrainPreset& preset : train_presets())
    if (preset.name == name) return &preset;
  return nullptr;
}

std::string train_preset_flags_text(const TrainPreset& preset) {
  std::string text;
  for (const TrainPresetFlag& flag : preset.flags) {
    text += (text.empty() ? "" : " ") + flag.name;
    if (!flag.value.empty()) text += " " + flag.value;
  }
  return text;
}

}  // namespace avhmm::cli
