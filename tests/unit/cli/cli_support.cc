#include "cli/cli_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace avhmm::test {

CommandRun run_cli(const std::string& args) {
  CommandRun run;
  // AVHMM_CLI overrides the built binary (e.g. a copy, while the build tree is relinked).
  const char* cli = std::getenv("AVHMM_CLI");
  const std::string command = std::string(cli && *cli ? cli : AVHMM_CLI_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string make_temp_dir(const std::string& stem) {
  std::string pattern = (std::filesystem::temp_directory_path() / (stem + "-XXXXXX")).string();
  return mkdtemp(pattern.data());
}

}  // namespace avhmm::test
