// `avhmm train CORPUS -o NAME.json`: stage 1 of the paper — the visual basis, the MFCC
// normalisation and the AV-HMM by Baum-Welch, written as NAME.json + NAME.bin.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "avhmm/augment/condition.h"
#include "avhmm/io/model_file.h"
#include "avhmm/io/voice_bank.h"
#include "avhmm/io/thread_pool.h"
#include "avhmm/io/model_date.h"
#include "avhmm/pipeline/dataset.h"
#include "avhmm/training/train_corpus.h"
#include "cli_options.h"
#include "commands.h"
#include "train_presets.h"

namespace avhmm::cli {

namespace {

// Sets each of the preset's flags that the command line did not give, as if it had been
// given, so its value is checked and stored by the option itself; explicit flags win.
void apply_preset(CLI::App* command, const TrainPreset& preset) {
  for (const TrainPresetFlag& flag : preset.flags) {
    CLI::Option* option = command->get_option_no_throw(flag.name);
    if (!option) throw CommandFailure{"preset " + preset.name + ": train has no option " + flag.name};
    if (option->count() > 0) continue;
    option->add_result(flag.value.empty() ? std::string("true") : flag.value);
    try {
      option->run_callback();
    } catch (const CLI::Error& e) {
      throw CommandFailure{"preset " + preset.name + ": " + flag.name + " " + flag.value + ": " + e.what()};
    }
  }
}

void print_presets() {
  for (const TrainPreset& preset : train_presets()) {
    std::printf("%s\n  %s\n  = %s\n", preset.name.c_str(), preset.description.c_str(),
                train_preset_flags_text(preset).c_str());
  }
}

}  // namespace

void add_train_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("train", "Train an AV-HMM model on an audio-visual corpus (stage 1)");
  struct Flags {
    std::string corpus, output, covariance = "full", context = "5";
    HmmConfiguration configuration;
    int components = 2;
    double frame_rate = 0;
    SelectionFlags selection;
    BaumWelchFlags baum_welch;
    bool quiet = false;
    double adapt_seconds = 0, adapt_prior_seconds = -1;
    MfccOptions mfcc;  // the front end's options the CLI exposes (the rest: MfccOptions defaults)
    bool adapt_mean_only = false;
    std::string notice;
    std::vector<double> augment_warp;
    std::string augment, augment_mode = "per-condition", voices;
    int streaming_lag = -1, streaming_history = -1, streaming_iterations = -1;
    double smoothing = 0;
    std::string preset;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("corpus", flags->corpus, "Corpus folder (docs/corpus.md)")->required();
  command->add_option("-o,--output", flags->output, "Model file NAME.json (NAME.bin is written beside it)")->required();
  command->add_option("--states,-N", flags->configuration.states, "States N")->capture_default_str();
  command->add_option("--mixtures,-M", flags->configuration.mixtures, "Gaussians per state M")->capture_default_str();
  command->add_option("--covariance", flags->covariance, "full or diagonal")
      ->check(CLI::IsMember({"full", "diagonal"}))
      ->capture_default_str();
  command->add_option("--context", flags->context,
                      "Context: tc stacks frames t-tc..t+tc; P:F stacks t-P..t+F (live latency grows with F only)")
      ->check([](const std::string& text) {
        const Result<ContextWindow> c = parse_context(text);
        return c.ok() ? std::string() : c.message();
      })
      ->capture_default_str();
  command->add_option("--components,-K", flags->components, "Visual components K")->capture_default_str();
  command->add_option("--seed", flags->configuration.seed, "Seed of k-means and FastICA")->capture_default_str();
  command->add_option("--frame-rate", flags->frame_rate, "Override the corpus frame rate (default: corpus.json's)");
  command->add_option("--adapt-seconds", flags->adapt_seconds,
                      "Adaptive MFCC normalisation (CMVN that follows the speaker and channel causally, the same in "
                      "training, batch and live): its time constant in s; 0 = the training set's statistics for all input")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  command->add_option("--adapt-prior-seconds", flags->adapt_prior_seconds,
                      "Weight of the training statistics as a prior, in s of input (default: --adapt-seconds)")
      ->check(CLI::Range(0.0, 3600.0));
  command->add_option("--audio-dims", flags->configuration.audio_dims,
                      "PCA of the stacked audio frames to this many dimensions (0 = none, the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_option("--visual-deltas", flags->configuration.visual_deltas,
                      "Dynamics in the AV-HMM's visual stream: 1 = [o_v; Δo_v], 2 = also ΔΔo_v; inversion then "
                      "estimates the whole track under that constraint (MLPG). 0 = none, the paper")
      ->check(CLI::Range(0, 2))
      ->capture_default_str();
  command->add_option("--num-ceps", flags->mfcc.num_ceps, "Cepstra c1..cN per frame")->capture_default_str();
  command->add_flag("--c0", flags->mfcc.include_c0, "Also c0 (the frame's log energy), first");
  command->add_option("--window", flags->mfcc.window_length_s, "MFCC analysis window in s (0 = two frame hops)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  command->add_option("--high-freq", flags->mfcc.high_freq_hz,
                      "Upper edge of the mel filterbank (Hz); at most half the lowest input rate the model should take "
                      "(4000 for 8 kHz audio)")
      ->capture_default_str();
  command->add_option("--low-freq", flags->mfcc.low_freq_hz, "Lower edge of the mel filterbank (Hz)")
      ->capture_default_str();
  command->add_flag("--adapt-mean-only", flags->adapt_mean_only, "Adapt the mean only (CMN), keep the training variances");
  command->add_option("--streaming-lag", flags->streaming_lag,
                      "Store the streaming lag L (frames) the model is meant to run at; engines, the page and "
                      "eval/invert --streaming then default to it (a live model: 0)")
      ->check(CLI::Range(0, kMaxModelLagFrames));
  command->add_option("--streaming-history", flags->streaming_history,
                      "Store the streaming history H (frames) the model is meant to run with")
      ->check(CLI::Range(0, kMaxModelLagFrames));
  command->add_option("--streaming-iterations", flags->streaming_iterations,
                      "Store the EM iterations per streaming window the model is meant to run with")
      ->check(CLI::Range(1, 1000));
  command->add_option("--smoothing", flags->smoothing,
                      "Store a Gaussian smoothing of the estimated track (sigma in frames) that batch and streaming "
                      "inversion of the model then apply; 0 = none")
      ->check(CLI::Range(0.0, kMaxSmoothingSigmaFrames))
      ->capture_default_str();
  command->add_option("--augment-warp", flags->augment_warp,
                      "Also train on copies of the corpus with the filterbank warped by these factors (linear VTLN, "
                      "e.g. 0.9,1.1): the same faces heard as from longer and shorter vocal tracts")
      ->delimiter(',')
      ->check(CLI::Range(0.7, 1.4));
  std::string recipes;
  for (const NamedRecipe& recipe : kNamedRecipes)
    recipes += std::string(recipes.empty() ? "" : "; ") + recipe.name + " = " + recipe.conditions;
  command->add_option("--augment", flags->augment,
                      "Also train on copies of the corpus under acoustic conditions, one copy per condition, numbers "
                      "drawn per utterance (docs/robustness.md): pink:SNR, babble:SNR[:TALKERS], room:RT60[:DRR], phone, "
                      "band:LOW-HIGH, gain:DB, dc:OFFSET, any number as LOW..HIGH, comma-separated; or a named recipe (" +
                          recipes + ")");
  command->add_option("--augment-mode", flags->augment_mode,
                      "How the copies train, all but own on their clean twin's state posteriors (keeps each state's "
                      "meaning): per-condition, a Gaussian of their own per condition and state; one-component, one "
                      "more per state for all; shared, into the clean Gaussians; own, plain extra utterances")
      ->check(CLI::IsMember({"per-condition", "one-component", "shared", "own"}))
      ->capture_default_str();
  command->add_option("--augment-weight", flags->configuration.twin_weight,
                      "How much a copy's frames count against its clean twin's (twin posteriors)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  command->add_option("--voices", flags->voices,
                      "Folder of other talkers' speech (.wav/.flac, one file per speaker used) that --augment's babble "
                      "is made of");
  command->add_option("--notice", flags->notice,
                      "Attribution and licence of the training data, stored in the model's provenance");
  command->add_flag("--quiet,-q", flags->quiet, "No progress on stderr");
  std::vector<std::string> preset_names;
  for (const TrainPreset& preset : train_presets()) preset_names.push_back(preset.name);
  command->add_option("--preset", flags->preset,
                      "A named recipe standing for a set of these flags (--list-presets); flags given beside it win")
      ->check(CLI::IsMember(preset_names));
  command->add_flag_callback(
      "--list-presets",
      [] {
        print_presets();
        throw CLI::Success();
      },
      "Print each preset's name, description and the flags it stands for, and exit");
  flags->selection.add(command, "all");
  flags->baum_welch.add(command);

  command->callback([flags, command] {
    const auto started = std::chrono::steady_clock::now();
    if (!flags->preset.empty()) {
      const TrainPreset* preset = find_train_preset(flags->preset);
      if (!preset) throw CommandFailure{"--preset " + flags->preset + ": no such preset (--list-presets)"};
      apply_preset(command, *preset);
      if (!flags->quiet) std::fprintf(stderr, "preset %s: %s\n", preset->name.c_str(), train_preset_flags_text(*preset).c_str());
    }
    const pipeline::UtteranceSelection selection = flags->selection.resolve();
    TrainingOptions options;
    options.hmm = flags->configuration;
    options.hmm.covariance = check(parse_covariance(flags->covariance));
    options.hmm.context = check(parse_context(flags->context));
    options.components = flags->components;
    options.mfcc = flags->mfcc;
    options.frame_rate_hz = flags->frame_rate;
    options.adapt_seconds = flags->adapt_seconds;
    options.adapt_prior_seconds = flags->adapt_prior_seconds;
    options.adapt_mean_only = flags->adapt_mean_only;
    options.augment_warp = flags->augment_warp;
    options.augment = flags->augment;
    using Mode = TrainingOptions::AugmentMode;
    options.augment_mode = flags->augment_mode == "own"             ? Mode::kOwn
                           : flags->augment_mode == "shared"        ? Mode::kShared
                           : flags->augment_mode == "one-component" ? Mode::kOneComponent
                                                                    : Mode::kPerCondition;
    options.streaming_lag = flags->streaming_lag;
    options.streaming_history = flags->streaming_history;
    options.streaming_iterations = flags->streaming_iterations;
    options.smoothing = flags->smoothing;
    options.notice = flags->notice;
    options.date = io::model_date_utc();
    options.baum_welch = flags->baum_welch.resolve();
    options.baum_welch.parallel_for = io::make_parallel_for(flags->baum_welch.threads);
    if (!flags->quiet) {
      options.baum_welch.progress = [](const IterationReport& r) {
        std::fprintf(stderr, "iteration %3d  log-likelihood %.6e  %.2f s\n", r.iteration, r.log_likelihood, r.seconds);
      };
    }
    const auto info = check(corpus::read_corpus_info(flags->corpus));
    std::vector<int> selected;
    const TrainingCorpus corpus = check(pipeline::read_training_corpus(flags->corpus, info, selection, &selected));
    if (!flags->voices.empty()) {
      io::VoiceBankFolder voices = check(io::VoiceBankFolder::Create(flags->voices));
      double rate = 0;  // babble is made at the corpus's one rate
      for (const TrainingUtterance& u : corpus.utterances) {
        if (u.samples.empty()) continue;
        if (rate > 0 && u.sample_rate_hz != rate)
          throw CommandFailure{"--voices: the corpus's utterances have more than one sample rate (" + u.id + "), "
                               "babble is made at one"};
        rate = u.sample_rate_hz;
      }
      if (rate > 0) options.augment_voices = *check(voices.at_rate(rate));
    }
    TrainingSummary summary;
    const auto progress = [&, quiet = flags->quiet](const TrainingProgress& p) {
      if (quiet) return true;
      if (p.stage == TrainingStage::kFeatures && p.done > 0 && (p.done == p.total || p.done % 25 == 0))
        std::fprintf(stderr, "\rutterance features %d/%d%s", p.done, p.total, p.done == p.total ? "\n" : "");
      if (p.stage == TrainingStage::kBaumWelch && p.done == 0) {  // the basis is built: summary has it
        const VisualBasisReport& b = summary.basis_report;
        std::fprintf(stderr, "visual basis: K=%d from %d frames (%d missing skipped), FastICA %s in %d iterations\n",
                     summary.components, b.frames_used, b.frames_skipped, b.ica_converged ? "converged" : "NOT converged",
                     b.ica_iterations);
        if (!summary.has_fap) std::fprintf(stderr, "no FAP mapping: %s\n", summary.fap_note.c_str());
      }
      return true;
    };
    const Model model = check(train_corpus(corpus, selected, options, progress, &summary));
    check(io::write_model_file(flags->output, model));
    const TrainingReport& report = summary.report;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::printf("wrote %s: N=%d M=%d %s context %s K=%d, %d sequences, %ld frames, log-likelihood %.6e, %s (%.1f s)\n",
                flags->output.c_str(), flags->configuration.states, flags->configuration.mixtures,
                flags->covariance.c_str(), context_name(options.hmm.context).c_str(), summary.components,
                report.num_sequences, report.total_frames, report.final_log_likelihood,
                report.converged ? "converged" : "iteration cap reached", seconds);
    if (report.floored_variances || report.repaired_covariances || report.reseeded_mixtures || report.dead_states) {
      std::printf("floors: %d variances floored, %d covariances repaired, %d mixtures re-seeded, %d dead states\n",
                  report.floored_variances, report.repaired_covariances, report.reseeded_mixtures, report.dead_states);
    }
  });
}

}  // namespace avhmm::cli
