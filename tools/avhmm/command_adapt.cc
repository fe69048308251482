// `avhmm adapt MODEL AUDIO_CORPUS -o MODEL2`: stage 2 of the paper — re-estimate the audio
// Gaussians (μ^a, Σ^a; π, A, c fixed) on a multi-speaker speech-only corpus and feed them
// back into the AV-HMM (rule `paper` or `conditional`, core/avhmm/hmm/audio_adaptation.h).
// The features use the model's own front end and normalisation, so the adapted Gaussians
// live in the space the model's inversion reads.
#include <cstdio>

#include "avhmm/hmm/audio_adaptation.h"
#include "avhmm/io/model_file.h"
#include "avhmm/io/thread_pool.h"
#include "avhmm/pipeline/dataset.h"
#include "avhmm/training/train_model.h"
#include "cli_options.h"
#include "commands.h"

namespace avhmm::cli {

void add_adapt_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("adapt", "Re-train a model's audio part on a speech-only corpus (stage 2)");
  struct Flags {
    std::string model, corpus, output, feedback = "conditional";
    SelectionFlags selection;
    BaumWelchFlags baum_welch;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("model", flags->model, "Model file NAME.json (stage 1)")->required();
  command->add_option("corpus", flags->corpus, "Speech corpus folder (audio-only or any corpus; marks are ignored)")
      ->required();
  command->add_option("-o,--output", flags->output, "Adapted model NAME.json")->required();
  command->add_option("--feedback", flags->feedback, "paper (replace audio blocks, repair) or conditional")
      ->check(CLI::IsMember({"paper", "conditional"}))
      ->capture_default_str();
  command->add_flag("--quiet,-q", flags->quiet, "No progress on stderr");
  flags->selection.add(command, "all");
  flags->baum_welch.add(command);

  command->callback([flags] {
    Model model = check(io::read_model_file(flags->model));
    if (!model.normalization) throw CommandFailure{flags->model + " has no feature normalisation"};
    pipeline::UtteranceSelection selection = flags->selection.resolve();
    auto corpus = check(pipeline::load_corpus(flags->corpus, selection, model.mfcc, &model.basis.head));
    auto audio = check(audio_observations_of(corpus, *model.normalization, model.context,
                                                       model.projection ? &*model.projection : nullptr));
    AdaptationOptions options;
    options.training = flags->baum_welch.resolve();
    options.training.parallel_for = io::make_parallel_for(flags->baum_welch.threads);
    // Other speakers' audio can be very improbable under a one-speaker model at first (seen:
    // the scaled recursions underflow on frame 0), so stage 2 runs in the log domain.
    options.training.forward_backward = ForwardBackwardKind::kLog;
    options.feedback = flags->feedback == "paper" ? FeedbackRule::kPaper : FeedbackRule::kConditional;
    if (!flags->quiet) {
      options.training.progress = [](const IterationReport& r) {
        std::fprintf(stderr, "iteration %3d  audio log-likelihood %.6e  %.2f s\n", r.iteration, r.log_likelihood,
                     r.seconds);
      };
    }
    const AdaptationResult result = check(adapt_audio(model.av, audio, options));
    model.av = result.model;
    model.provenance.corpus += " + adapted on " + corpus.info.name + " (" + flags->feedback + " feedback)";
    check(io::write_model_file(flags->output, model));
    std::printf("wrote %s: audio part re-estimated on %zu utterances, %s feedback", flags->output.c_str(),
                corpus.utterances.size(), flags->feedback.c_str());
    if (options.feedback == FeedbackRule::kPaper) {
      std::printf(", %d joint covariances repaired (smallest cross-covariance shrink %.3f)",
                  result.feedback.repaired_covariances, result.feedback.smallest_shrink);
    }
    std::printf("\n");
  });
}

}  // namespace avhmm::cli
