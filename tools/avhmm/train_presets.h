// The named training recipes of `avhmm train --preset NAME` (`--list-presets` prints them):
// each stands for a list of train flags, so a recipe is spelled once, here, and the CLI, its
// tests and docs/cli.md read it from this table. Flags given explicitly beside a preset win.
#pragma once

#include <string>
#include <vector>

namespace avhmm::cli {

struct TrainPresetFlag {
  std::string name;   // the long flag, "--states"
  std::string value;  // its value, "8"; "" for a switch such as "--c0"
};

struct TrainPreset {
  std::string name;         // "paper-full"
  std::string description;  // one line: what the recipe is and where its figures are
  std::vector<TrainPresetFlag> flags;
};

// Every preset, in the order --list-presets prints them.
const std::vector<TrainPreset>& train_presets();

// The preset called `name`, nullptr when there is none.
const TrainPreset* find_train_preset(const std::string& name);

// The flags a preset stands for as one command-line fragment: "--states 4 --mixtures 2 …".
std::string train_preset_flags_text(const TrainPreset& preset);

}  // namespace avhmm::cli
