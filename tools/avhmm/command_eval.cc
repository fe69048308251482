// `avhmm eval MODEL TEST_CORPUS`: AMSE and ACC of a model's estimates on held-out data.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/corpus_faces.h"
#include "avhmm/evaluation/lip_opening_score.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/io/model_file.h"
#include "avhmm/pipeline/evaluate.h"
#include "cli_options.h"
#include "commands.h"

namespace avhmm::cli {

namespace {

template <class Flags>
void run_opening(const Model& model, const Flags& flags, const pipeline::UtteranceSelection& selection,
                 const pipeline::EvaluationOptions& options) {
  const corpus::CorpusInfo info = check(corpus::read_corpus_info(flags.corpus));
  if (info.audio_only) check(Status::Error(info.name + " is audio-only: --opening needs lip marks"));
  const CorpusLayout layout = corpus::corpus_layout(info);
  check(corpus_lip_opening_marks(info.name, layout));  // before any audio is read
  const auto test = check(pipeline::load_corpus(flags.corpus, selection, model.mfcc, lip_opening_head_reference(model, layout)));
  auto result = check(score_lip_opening(model, test, {options}));
  const double frame_ms = 1000 / model.mfcc.frame_rate_hz;
  if (flags.scan_offsets_ms > 0) {
    // Both columns at every offset: the level meter's does not depend on the model, so a
    // peak away from 0 in both says the recording's sound track is shifted.
    const int reach = static_cast<int>(std::floor(flags.scan_offsets_ms / frame_ms + 1e-9));
    int best_model = 0, best_level = 0;
    double peak_model = -2, peak_level = -2;
    std::printf("A/V offset scan on %s (+ = the sound comes after the lips): mean r over utterances\n", flags.corpus.c_str());
    std::printf("  offset_ms   model   level meter\n");
    for (int k = -reach; k <= reach; ++k) {
      check(rescore_lip_opening(&result, k));
      std::printf("  %+9.0f  %+.3f  %+.3f\n", k * frame_ms, result.mean_r, result.mean_level_r);
      if (result.mean_r > peak_model) peak_model = result.mean_r, best_model = k;
      if (result.mean_level_r > peak_level) peak_level = result.mean_level_r, best_level = k;
    }
    std::printf("peaks: model %+.0f ms (r %+.3f), level meter %+.0f ms (r %+.3f)\n", best_model * frame_ms, peak_model,
                best_level * frame_ms, peak_level);
    return;
  }
  const int offset = static_cast<int>(std::lround(flags.av_offset_ms / frame_ms));
  if (offset != 0) check(rescore_lip_opening(&result, offset));
  const char* measured = result.measured_inner ? "inner" : "outer";
  if (!flags.dump.empty()) {
    std::filesystem::create_directories(flags.dump);
    for (const auto& u : result.utterances) {
      io::CsvTable table;
      table.header = {"t_s", "measured_opening", "estimated_opening", "log_energy"};
      table.values.resize(u.measured.size(), 4);
      for (Eigen::Index t = 0; t < u.measured.size(); ++t) {
        table.values.row(t) << t / model.mfcc.frame_rate_hz, u.measured(t), u.estimated(t), u.level(t);
      }
      check(io::write_csv(flags.dump + "/" + u.id + ".csv", table));
    }
  }
  if (flags.json) {
    nlohmann::json out = {{"opening_r", result.mean_r}, {"level_r", result.mean_level_r}, {"scored", result.scored},
                          {"av_offset_ms", offset * frame_ms},
                          {"measured_lips", measured}, {"method", flags.inversion.method}, {"streaming", options.streaming}};
    if (options.streaming) {
      out["lag_frames"] = options.stream.lag_frames;
      out["latency_ms"] = 1000 * streaming_latency_seconds(model, options.stream.lag_frames);
    }
    out["utterances"] = nlohmann::json::array();
    const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    for (const auto& u : result.utterances)
      out["utterances"].push_back({{"id", u.id}, {"frames", u.frames}, {"opening_r", number(u.r)}, {"level_r", number(u.level_r)}});
    std::cout << out.dump(1) << "\n";
    return;
  }
  std::printf("lip opening, %s on %s: %zu utterances, measured from the %s-lip midpoints%s\n",
              flags.inversion.method.c_str(), flags.corpus.c_str(), result.utterances.size(), measured,
              result.measured_inner ? "" : " (the corpus has no inner-lip marks)");
  if (offset != 0) std::printf("scored with the sound %+.0f ms after the lips (--av-offset-ms)\n", offset * frame_ms);
  for (const auto& u : result.utterances)
    std::printf("  %-24s %5d frames  r %+.3f  level meter %+.3f\n", u.id.c_str(), u.frames, u.r, u.level_r);
  std::printf("mean over %d     r %+.3f  level meter %+.3f\n", result.scored, result.mean_r, result.mean_level_r);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("eval", "Score a model on a test corpus: AMSE (eq. 11) and ACC (eq. 12)");
  struct Flags {
    std::string model, corpus;
    InversionFlags inversion;
    SelectionFlags selection;
    bool json = false;
    bool opening = false;
    std::string dump;
    double av_offset_ms = 0, scan_offsets_ms = 0;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("model", flags->model, "Model file NAME.json")->required();
  command->add_option("corpus", flags->corpus, "Test corpus folder")->required();
  flags->inversion.add(command);
  command->add_flag("--json", flags->json, "Print the scores as JSON");
  command->add_flag("--opening", flags->opening,
                    "Score the lip opening instead (any corpus with lip midpoints: other marks, speakers, rates): per "
                    "utterance Pearson r of estimated vs measured opening, beside the level meter's r");
  command->add_option("--av-offset-ms", flags->av_offset_ms,
                      "With --opening: score as if the sound came this long after the lips (a delayed sound track; "
                      "rounded to frames)");
  command->add_option("--scan-offsets", flags->scan_offsets_ms,
                      "With --opening: print the mean r of the model and the level meter at every offset within "
                      "+-MS and where the level meter peaks (a model-free check of the recording's sync)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--dump", flags->dump, "Write DIR/ID.csv per utterance: t_s,true_v1..K,est_v1..K");
  flags->selection.add(command, "all");

  command->callback([flags] {
    const pipeline::UtteranceSelection selection = flags->selection.resolve();
    const Model model = check(io::read_model_file(flags->model));
    const pipeline::EvaluationOptions options = flags->inversion.resolve(model);
    if (!flags->opening && (flags->av_offset_ms != 0 || flags->scan_offsets_ms > 0))
      check(Status::Error("--av-offset-ms and --scan-offsets score the lip opening: add --opening"));
    if (flags->opening) {
      run_opening(model, *flags, selection, options);
      return;
    }
    const auto test = check(pipeline::load_corpus(flags->corpus, selection, model.mfcc, &model.basis.head));
    const auto result = check(pipeline::evaluate(model, test, options));
    if (!flags->dump.empty()) {
      std::filesystem::create_directories(flags->dump);
      for (const auto& u : result.utterances) {
        io::CsvTable table;
        table.header = {"t_s"};
        const Eigen::Index k = u.truth.cols();
        for (Eigen::Index i = 0; i < k; ++i) table.header.push_back("true_v" + std::to_string(i + 1));
        for (Eigen::Index i = 0; i < k; ++i) table.header.push_back("est_v" + std::to_string(i + 1));
        table.values.resize(u.truth.rows(), 1 + 2 * k);
        for (Eigen::Index t = 0; t < u.truth.rows(); ++t) table.values(t, 0) = t / model.mfcc.frame_rate_hz;
        table.values.middleCols(1, k) = u.truth;
        table.values.rightCols(k) = u.estimate;
        check(io::write_csv(flags->dump + "/" + u.id + ".csv", table));
      }
    }
    if (flags->json) {
      nlohmann::json out = {{"amse", result.pooled.amse}, {"acc", result.pooled.acc}, {"frames", result.frames},
                            {"method", flags->inversion.method}, {"streaming", options.streaming}};
      if (options.streaming) {
        out["lag_frames"] = options.stream.lag_frames;
        out["latency_ms"] = 1000 * streaming_latency_seconds(model, options.stream.lag_frames);
      }
      out["utterances"] = nlohmann::json::array();
      for (const auto& u : result.utterances) {
        nlohmann::json entry = {{"id", u.id}, {"frames", u.frames}};
        entry["amse"] = u.scored ? nlohmann::json(u.scores.amse) : nlohmann::json(nullptr);
        entry["acc"] = u.scored ? nlohmann::json(u.scores.acc) : nlohmann::json(nullptr);
        out["utterances"].push_back(entry);
      }
      std::cout << out.dump(1) << "\n";
      return;
    }
    double sum_acc = 0, sum_amse = 0;
    int scored = 0;
    for (const auto& u : result.utterances) {
      if (!u.scored) continue;
      sum_acc += u.scores.acc;
      sum_amse += u.scores.amse;
      ++scored;
    }
    std::printf("%s on %s: %zu utterances, %d frames\n", flags->inversion.method.c_str(), flags->corpus.c_str(),
                result.utterances.size(), result.frames);
    std::printf("pooled          AMSE %.4f  ACC %.4f\n", result.pooled.amse, result.pooled.acc);
    if (scored > 0) {
      std::printf("per-utterance   AMSE %.4f  ACC %.4f  (mean over %d utterances, each by its own sigma)\n",
                  sum_amse / scored, sum_acc / scored, scored);
    }
  });
}

}  // namespace avhmm::cli
