// Running the avhmm CLI from the unit tests of every area: exit code and captured output
// of one invocation, and a fresh temporary folder.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace avhmm::test {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `avhmm ARGS` (ARGS already shell-quoted where needed). AVHMM_CLI overrides the built
// binary (e.g. a copy, while the build tree is being relinked).
inline CliRun run_cli(const std::string& args) {
  const char* cli = std::getenv("AVHMM_CLI");
  const std::string command = "'" + std::string(cli && *cli ? cli : AVHMM_CLI_PATH) + "' " + args + " 2>&1";
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// A file's whole contents, byte for byte ("" when it cannot be read).
inline std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh temporary folder for one test; the caller removes it.
inline std::string make_temp_dir(const std::string& stem) {
  std::string pattern = (std::filesystem::temp_directory_path() / (stem + "-XXXXXX")).string();
  return mkdtemp(pattern.data());
}

}  // namespace avhmm::test
