// `avhmm version`: prints the library version (also `avhmm --version`).
#include <iostream>

#include "avhmm/version.h"
#include "commands.h"

namespace avhmm::cli {

void add_version_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("version", "Print the avhmm version");
  command->callback([] { std::cout << "avhmm " << kVersion << "\n"; });
}

}  // namespace avhmm::cli
