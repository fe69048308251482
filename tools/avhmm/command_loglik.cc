// `avhmm loglik MODEL.json FEATURES.csv|DIR …`: log P(O | λ) of each feature sequence under
// the model's HMM, for checks against peers (tests/bench/bench_hmm.sh). One CSV = one sequence of
// rows o_t [T, D] (D = the model's dim, already normalised and stacked as the model
// expects); a folder stands for its seq_*.csv in name order (the peers' layout). A header
// row is optional: a first row of numbers is data. Prints "file,frames,log_likelihood".
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "avhmm/hmm/baum_welch.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/io/model_file.h"
#include "commands.h"

namespace avhmm::cli {
namespace {

std::vector<std::string> expand(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& input : inputs) {
    if (!std::filesystem::is_directory(input)) {
      files.push_back(input);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(input)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("seq_", 0) == 0 && entry.path().extension() == ".csv") found.push_back(entry.path().string());
    }
    if (found.empty()) throw CommandFailure{input + ": no seq_*.csv files in this folder"};
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

bool is_number(const std::string& cell) {
  const char* begin = cell.c_str();
  char* end = nullptr;
  std::strtod(begin, &end);
  const char* stop = begin + cell.size();
  return end != begin && std::all_of(static_cast<const char*>(end), stop,
                                     [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
}

// Reads a feature CSV with or without a header row.
Eigen::MatrixXd read_features(const std::string& path) {
  std::string text = check(io::read_file(path));
  const std::string first = text.substr(0, text.find('\n'));
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (std::size_t comma; (comma = first.find(',', start)) != std::string::npos; start = comma + 1)
    cells.push_back(first.substr(start, comma - start));
  cells.push_back(first.substr(start));
  if (std::all_of(cells.begin(), cells.end(), is_number)) {
    std::string header;
    for (std::size_t c = 0; c < cells.size(); ++c) header += (c ? ",x" : "x") + std::to_string(c);
    text = header + "\n" + text;
  }
  return check(io::parse_csv(text, path)).values;
}

}  // namespace

void add_loglik_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("loglik", "Per-sequence log-likelihood of feature rows under a model's HMM");
  struct Flags {
    std::string model;
    std::vector<std::string> inputs;
    bool scaled = false;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("model", flags->model, "Model file NAME.json")->required();
  command->add_option("features", flags->inputs, "Feature CSVs [T, D] (one sequence each) or folders of seq_*.csv")
      ->required();
  command->add_flag("--scaled", flags->scaled, "Use the scaled forward recursion (default: log domain)");
  command->callback([flags] {
    const Model model = check(io::read_model_file(flags->model));
    const GmmHmm& hmm = model.av.hmm;
    const ForwardBackwardKind kind = flags->scaled ? ForwardBackwardKind::kScaled : ForwardBackwardKind::kLog;
    double total = 0;
    long frames = 0;
    std::printf("file,frames,log_likelihood\n");
    for (const std::string& file : expand(flags->inputs)) {
      const Eigen::MatrixXd x = read_features(file);
      if (x.cols() != hmm.dim())
        throw CommandFailure{file + ": " + std::to_string(x.cols()) + " columns, expected the model's D = " +
                             std::to_string(hmm.dim()) + " (audio " + std::to_string(model.av.audio_dim) +
                             " + visual " + std::to_string(model.av.visual_dim()) + ")"};
      const Result<double> ll = sequence_log_likelihood(hmm, x, kind);
      if (!ll.ok()) throw CommandFailure{file + ": " + ll.message()};
      std::printf("%s,%ld,%.17g\n", file.c_str(), static_cast<long>(x.rows()), *ll);
      total += *ll;
      frames += x.rows();
    }
    std::printf("total,%ld,%.17g\n", frames, total);
  });
}

}  // namespace avhmm::cli
