// `avhmm sweep TRAIN TEST --states 3:20 --mixtures 2:19 --context 2:5 --covariance full,diagonal
// -o results.csv`: the paper's grid. Every configuration is an independent task: `--list`
// prints them, `--task I` runs one (for a job array), and without --task every task not yet
// in results.csv runs on --jobs local threads. Each finished task appends one line with a
// single write to the O_APPEND file, so parallel or killed runs never lose or mix lines and
// a rerun resumes where it stopped.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "avhmm/io/model_date.h"
#include "avhmm/io/thread_pool.h"
#include "avhmm/pipeline/dataset.h"
#include "avhmm/pipeline/evaluate.h"
#include "avhmm/training/train_model.h"
#include "cli_options.h"
#include "commands.h"

namespace avhmm::cli {
namespace {

// "3:20" (inclusive range), "4", or "2,4,8".
std::vector<int> parse_int_list(const std::string& text, const std::string& flag) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t colon = item.find(':');
    try {
      if (colon == std::string::npos) {
        out.push_back(std::stoi(item));
      } else {
        const int first = std::stoi(item.substr(0, colon)), last = std::stoi(item.substr(colon + 1));
        if (last < first) throw CommandFailure{flag + " range '" + item + "' is empty"};
        for (int v = first; v <= last; ++v) out.push_back(v);
      }
    } catch (const std::logic_error&) {
      throw CommandFailure{flag + " '" + text + "' is not a list like 3:20 or 2,4,8"};
    }
  }
  if (out.empty()) throw CommandFailure{flag + " is empty"};
  return out;
}

struct Task {
  int index;
  CovarianceType covariance;
  int context, states, mixtures;
  std::string key() const {
    return std::string(covariance_name(covariance)) + "," + std::to_string(states) + "," +
           std::to_string(mixtures) + "," + std::to_string(context);
  }
};

const char* kHeader =
    "task,covariance,states,mixtures,context,amse,acc,amse_mmse,acc_mmse,amse_viterbi,acc_viterbi,"
    "train_log_likelihood,iterations,train_s,eval_s\n";

std::set<std::string> finished_keys(const std::string& path) {
  std::set<std::string> keys;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string task, cov, n, m, tc;
    if (std::getline(fields, task, ',') && std::getline(fields, cov, ',') && std::getline(fields, n, ',') &&
        std::getline(fields, m, ',') && std::getline(fields, tc, ',') && task != "task") {
      keys.insert(cov + "," + n + "," + m + "," + tc);
    }
  }
  return keys;
}

void append_line(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) throw CommandFailure{"cannot open " + path + " for appending"};
  if (::lseek(fd, 0, SEEK_END) == 0) (void)!::write(fd, kHeader, std::strlen(kHeader));
  const ssize_t n = ::write(fd, line.data(), line.size());
  ::close(fd);
  if (n != static_cast<ssize_t>(line.size())) throw CommandFailure{"cannot append to " + path};
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("sweep", "The paper's grid over N, M, tc and covariance type (resumable)");
  struct Flags {
    std::string train, test, output, states = "3:20", mixtures = "2:19", context = "2:5", covariance = "full,diagonal";
    SelectionFlags train_selection, test_selection;
    BaumWelchFlags baum_welch;
    int task = -1, jobs = 0, components = 2;
    uint64_t seed = 1;
    bool list = false;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("train", flags->train, "Training corpus folder")->required();
  command->add_option("test", flags->test, "Test corpus folder (may be the same folder with --test-part test)")->required();
  command->add_option("-o,--output", flags->output, "Results CSV (appended to; finished tasks are skipped)");
  command->add_option("--states", flags->states, "N values")->capture_default_str();
  command->add_option("--mixtures", flags->mixtures, "M values")->capture_default_str();
  command->add_option("--context", flags->context, "tc values")->capture_default_str();
  command->add_option("--covariance", flags->covariance, "full, diagonal or both")->capture_default_str();
  command->add_option("--components,-K", flags->components, "Visual components K")->capture_default_str();
  command->add_option("--seed", flags->seed, "Training seed")->capture_default_str();
  command->add_flag("--list", flags->list, "Print the tasks (index, covariance, N, M, tc) and exit");
  command->add_option("--task", flags->task, "Run only task I (job arrays: I = $SLURM_ARRAY_TASK_ID)");
  command->add_option("--jobs,-j", flags->jobs, "Tasks run at once (0 = all cores)")->capture_default_str();
  command->add_option("--train-part", flags->train_selection.part, "Utterances of TRAIN: all, train, test")
      ->capture_default_str();
  command->add_option("--test-part", flags->test_selection.part, "Utterances of TEST: all, train, test")
      ->capture_default_str();
  command->add_option("--every", flags->train_selection.selection.every, "N of the train/test split")->capture_default_str();
  flags->baum_welch.add(command);

  command->callback([flags] {
    std::vector<Task> tasks;
    std::vector<CovarianceType> covariances;
    std::stringstream cov_list(flags->covariance);
    for (std::string c; std::getline(cov_list, c, ',');) covariances.push_back(check(parse_covariance(c)));
    for (CovarianceType cov : covariances)
      for (int tc : parse_int_list(flags->context, "--context"))
        for (int n : parse_int_list(flags->states, "--states"))
          for (int m : parse_int_list(flags->mixtures, "--mixtures"))
            tasks.push_back(Task{static_cast<int>(tasks.size()), cov, tc, n, m});
    if (flags->list) {
      for (const Task& t : tasks) {
        std::printf("%d %s N=%d M=%d tc=%d\n", t.index, covariance_name(t.covariance), t.states, t.mixtures,
                    t.context);
      }
      return;
    }
    if (flags->output.empty()) throw CommandFailure{"--output is required unless --list"};
    if (flags->task >= static_cast<int>(tasks.size())) {
      throw CommandFailure{"--task " + std::to_string(flags->task) + " is out of range: there are " +
                           std::to_string(tasks.size()) + " tasks (0.." + std::to_string(tasks.size() - 1) + ")"};
    }
    const std::set<std::string> done = finished_keys(flags->output);
    std::vector<Task> todo;
    for (const Task& t : tasks) {
      if ((flags->task < 0 || t.index == flags->task) && !done.count(t.key())) todo.push_back(t);
    }
    std::fprintf(stderr, "sweep: %zu tasks in the grid, %zu finished in %s, %zu to run now\n", tasks.size(),
                 done.size(), flags->output.c_str(), todo.size());
    if (flags->train == flags->test && flags->train_selection.part == flags->test_selection.part) {
      std::fprintf(stderr, "warning: training and testing on the same utterances (use --train-part train --test-part test)\n");
    }
    if (todo.empty()) return;

    flags->test_selection.selection.every = flags->train_selection.selection.every;
    const pipeline::UtteranceSelection train_selection = flags->train_selection.resolve();
    const pipeline::UtteranceSelection test_selection = flags->test_selection.resolve();
    auto info = check(corpus::read_corpus_info(flags->train));
    MfccOptions mfcc;
    mfcc.frame_rate_hz = info.frame_rate_hz;
    auto train = check(pipeline::load_corpus(flags->train, train_selection, mfcc, nullptr));
    VisualBasisOptions basis_options;
    basis_options.num_components = flags->components;
    basis_options.ica.seed = flags->seed;
    const auto prepared = check(prepare_training(std::move(train), mfcc, basis_options));
    const auto test = check(pipeline::load_corpus(flags->test, test_selection, mfcc, &prepared.basis.head));

    std::mutex log_mutex;
    std::atomic<int> finished{0};
    std::string first_error;
    const auto started = std::chrono::steady_clock::now();
    io::parallel_for(static_cast<int>(todo.size()), [&](int i) {
      const Task& task = todo[i];
      try {
        const auto t0 = std::chrono::steady_clock::now();
        HmmConfiguration configuration{task.states, task.mixtures, task.covariance,
                                                 ContextWindow::symmetric(task.context), flags->seed};
        BaumWelchOptions options = flags->baum_welch.resolve();  // serial inside a task: tasks are the parallelism
        TrainingReport report;
        const Model model = check(train_model(prepared, configuration, options, flags->train, io::model_date_utc(), &report));
        const auto t1 = std::chrono::steady_clock::now();
        double scores[3][2];
        const InversionMethod methods[3] = {InversionMethod::kHmmi, InversionMethod::kMmse, InversionMethod::kViterbi};
        for (int k = 0; k < 3; ++k) {
          pipeline::EvaluationOptions eval;
          eval.method = methods[k];
          const auto result = check(pipeline::evaluate(model, test, eval));
          scores[k][0] = result.pooled.amse;
          scores[k][1] = result.pooled.acc;
        }
        const double train_s = std::chrono::duration<double>(t1 - t0).count();
        const double eval_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        char line[512];
        std::snprintf(line, sizeof(line), "%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.9e,%zu,%.2f,%.2f\n", task.index,
                      task.key().c_str(), scores[0][0], scores[0][1], scores[1][0], scores[1][1], scores[2][0],
                      scores[2][1], report.final_log_likelihood, report.iterations.size(), train_s, eval_s);
        std::lock_guard<std::mutex> lock(log_mutex);
        append_line(flags->output, line);
        const int count = ++finished;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        std::fprintf(stderr, "[%d/%zu] %s N=%d M=%d tc=%d: AMSE %.3f ACC %.3f (%.0f s elapsed, ~%.0f s left)\n", count,
                     todo.size(), covariance_name(task.covariance), task.states, task.mixtures, task.context,
                     scores[0][0], scores[0][1], elapsed, elapsed / count * (todo.size() - count));
      } catch (const CommandFailure& failure) {
        std::lock_guard<std::mutex> lock(log_mutex);
        std::fprintf(stderr, "task %d (%s) failed: %s\n", task.index, task.key().c_str(), failure.message.c_str());
        if (first_error.empty()) first_error = "task " + std::to_string(task.index) + ": " + failure.message;
      }
    }, flags->jobs);
    if (!first_error.empty()) throw CommandFailure{first_error + " (finished tasks are saved; rerun to retry)"};
  });
}

}  // namespace avhmm::cli
