// Temporary folders and small helpers for the corpus tests.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include "cli_runner.h"
#include "avhmm/io/atomic_file.h"

namespace avhmm::test {

// A fresh folder under the system temp dir, removed with the object.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = (std::filesystem::temp_directory_path() /
             ("avhmm_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
                .string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Every file of a folder tree (relative path → bytes).
inline std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      out[std::filesystem::relative(e.path(), dir).string()] = io::read_file(e.path().string()).value();
  return out;
}

// Runs the CLI with `args`; returns the exit status, stdout+stderr in *output.
inline int run_cli(const std::string& args, std::string* output) {
  const CliRun run = run_cli(args);
  if (output) *output = run.output;
  return run.exit_code;
}

}  // namespace avhmm::test
