// The CLI's subcommands. Each file tools/avhmm/command_NAME.cc defines add_NAME_command,
// which registers its options on the app and its callback; main() only lists them.
#pragma once

#include <CLI/CLI.hpp>

#include "avhmm/common/result.h"

namespace avhmm::cli {

// Thrown from a subcommand callback to end the program with a message and an exit code;
// main() prints "avhmm NAME: message" to stderr. (Exceptions are fine in the tools; only
// the core is built without them.)
struct CommandFailure {
  std::string message;
  int exit_code = 1;
};

// Turns a failed Status into a CommandFailure.
inline void check(const Status& status) {
  if (!status.ok()) throw CommandFailure{status.message()};
}
template <class T>
T check(Result<T> result) {
  if (!result.ok()) throw CommandFailure{result.message()};
  return std::move(result).value();
}

void add_version_command(CLI::App& app);
void add_fap_command(CLI::App& app);
void add_corpus_command(CLI::App& app);
void add_basis_command(CLI::App& app);
void add_project_command(CLI::App& app);
void add_mfcc_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_invert_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_loglik_command(CLI::App& app);
void add_track_command(CLI::App& app);
// `corpus import video`, registered by command_corpus.cc, defined in command_track.cc.
void add_corpus_import_video(CLI::App* import);
void add_sweep_command(CLI::App& app);
void add_plot_command(CLI::App& app);
void add_adapt_command(CLI::App& app);
void add_degrade_command(CLI::App& app);
void add_map_command(CLI::App& app);

}  // namespace avhmm::cli
