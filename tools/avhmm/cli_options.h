// Options several subcommands share (utterance selection, Baum-Welch settings), so that
// they are spelled and documented the same everywhere.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "avhmm/hmm/baum_welch.h"
#include "avhmm/pipeline/dataset.h"
#include "commands.h"

namespace avhmm::cli {

struct SelectionFlags {
  std::string part = "all";
  pipeline::UtteranceSelection selection;

  void add(CLI::App* command, const std::string& default_part) {
    part = default_part;
    command->add_option("--part", part, "Which utterances: all, train (all but every N-th) or test (every N-th)")
        ->check(CLI::IsMember({"all", "train", "test"}))
        ->capture_default_str();
    command->add_option("--every", selection.every, "N of the train/test split, in utterance-id order")
        ->capture_default_str();
    command->add_option("--offset", selection.offset, "First test utterance's position in the split")
        ->capture_default_str();
  }
  pipeline::UtteranceSelection resolve() {
    selection.part = check(pipeline::parse_part(part));
    return selection;
  }
};

struct BaumWelchFlags {
  BaumWelchOptions options;
  int threads = 0;

  void add(CLI::App* command) {
    command->add_option("--iterations", options.max_iterations, "Baum-Welch iterations at most")->capture_default_str();
    command->add_option("--tolerance", options.tolerance, "Stop at this relative log-likelihood change")
        ->capture_default_str();
    command->add_option("--ridge", options.ridge, "Added to every full covariance's diagonal")->capture_default_str();
    command->add_option("--variance-floor", options.variance_floor, "Variance floor, × the data's global variance")
        ->capture_default_str();
    command->add_option("--threads", threads, "Threads for training (0 = all cores)")->capture_default_str();
  }
};

}  // namespace avhmm::cli
