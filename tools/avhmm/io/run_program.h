// Running another program from the tools (node for the face mesh, ffmpeg for audio): argv
// without a shell, stdin and stdout on /dev/null, stderr collected line by line.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace avhmm::io {

struct ProgramRun {
  int exit_code = -1;       // -1: killed by a signal or could not be started
  bool not_found = false;   // argv[0] is not on PATH (or not executable)
  std::string stderr_text;  // everything it wrote to stderr
};

// Runs args[0] with args; `on_line` (if set) gets each stderr line as it arrives.
ProgramRun run_program(const std::vector<std::string>& args,
                       const std::function<void(const std::string&)>& on_line = {});

// The last non-empty line of a program's stderr (for error messages).
std::string last_line(const std::string& text);

}  // namespace avhmm::io
