// `avhmm plot RESULTS.csv -o DIR [--trajectory TRACK.csv]`: the paper's Fig. 3 (heat maps
// over N × M) and Fig. 4 (true vs estimated trajectories), drawn by matplotlib from
// tools/plot/plot_results.py (Debian's python3-matplotlib).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "commands.h"

namespace avhmm::cli {

void add_plot_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("plot", "Heat maps of sweep results and inversion trajectories (PNG + SVG)");
  struct Flags {
    std::string results, output;
    std::vector<std::string> trajectories;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("results", flags->results, "Results CSV of avhmm sweep");
  command->add_option("-o,--output", flags->output, "Output folder")->required();
  command->add_option("--trajectory", flags->trajectories, "Track CSV of avhmm eval --dump (repeatable)");
  command->callback([flags] {
    // The script ships in the source tree; AVHMM_PLOT_SCRIPT overrides where it is.
    const char* override_path = std::getenv("AVHMM_PLOT_SCRIPT");
    const std::string script = override_path ? override_path : AVHMM_SOURCE_DIR "/tools/plot/plot_results.py";
    if (!std::filesystem::exists(script)) throw CommandFailure{"plot script not found: " + script};
    if (flags->results.empty() && flags->trajectories.empty()) throw CommandFailure{"nothing to plot: give RESULTS.csv or --trajectory"};
    std::vector<std::string> args = {"/usr/bin/python3", script, "-o", flags->output};
    if (!flags->results.empty()) args.push_back(flags->results);
    for (const std::string& t : flags->trajectories) {
      args.push_back("--trajectory");
      args.push_back(t);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      execv(argv[0], argv.data());
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      throw CommandFailure{"plotting failed (needs /usr/bin/python3 with matplotlib: apt-get install python3-matplotlib)"};
    }
  });
}

}  // namespace avhmm::cli
