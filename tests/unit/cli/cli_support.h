// Running the avhmm CLI from tests: exit code and captured output of one invocation.
#pragma once

#include <string>

namespace avhmm::test {

struct CommandRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `avhmm ARGS` (ARGS already shell-quoted where needed).
CommandRun run_cli(const std::string& args);

// A fresh temporary folder for one test, removed by the caller when wanted.
std::string make_temp_dir(const std::string& stem);

}  // namespace avhmm::test
