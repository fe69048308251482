// Options several subcommands share (utterance selection, Baum-Welch settings), so that
// they are spelled and documented the same everywhere.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/inversion/visual_smoothing.h"
#include "avhmm/pipeline/dataset.h"
#include "avhmm/pipeline/evaluate.h"
#include "commands.h"

namespace avhmm::cli {

struct SelectionFlags {
  std::string part = "all";
  pipeline::UtteranceSelection selection;

  void add(CLI::App* command, const std::string& default_part) {
    part = default_part;
    command->add_option("--part", part, "Which utterances: all, train (all but every N-th) or test (every N-th)")
        ->check(CLI::IsMember({"all", "train", "test"}))
        ->capture_default_str();
    command->add_option("--every", selection.every, "N of the train/test split, in utterance-id order")
        ->capture_default_str();
    command->add_option("--offset", selection.offset, "First test utterance's position in the split")
        ->capture_default_str();
  }
  pipeline::UtteranceSelection resolve() {
    selection.part = check(pipeline::parse_part(part));
    return selection;
  }
};

struct BaumWelchFlags {
  BaumWelchOptions options;
  int threads = 0;
  std::string kernel = "auto";

  void add(CLI::App* command) {
    command->add_option("--iterations", options.max_iterations, "Baum-Welch iterations at most")->capture_default_str();
    command->add_option("--tolerance", options.tolerance, "Stop at this relative log-likelihood change")
        ->capture_default_str();
    command->add_option("--ridge", options.ridge, "Added to every full covariance's diagonal")->capture_default_str();
    command->add_option("--variance-floor", options.variance_floor, "Variance floor, × the data's global variance")
        ->capture_default_str();
    command->add_option("--threads", threads, "Threads for training (0 = all cores)")->capture_default_str();
    command->add_option("--kernel", kernel,
                        "Density and statistics kernel: auto (the fastest this CPU has), portable (the same "
                        "model bits on every CPU), avx2 or avx512 (avx2's bits, wider registers)")
        ->check(CLI::IsMember({"auto", "portable", "avx2", "avx512"}))
        ->capture_default_str();
  }
  // The options with --kernel applied; fails when this CPU lacks the kernel asked for.
  BaumWelchOptions resolve() const {
    BaumWelchOptions out = options;
    if (kernel == "portable") out.kernel = ProjectionKernel::kPortable;
    if (kernel == "avx2") {
      if (!projection_kernel_supported(ProjectionKernel::kAvx2Fma)) {
        throw CommandFailure{"--kernel avx2: this CPU has no AVX2+FMA (use auto or portable)"};
      }
      out.kernel = ProjectionKernel::kAvx2Fma;
    }
    if (kernel == "avx512") {
      if (!projection_kernel_supported(ProjectionKernel::kAvx512)) {
        throw CommandFailure{"--kernel avx512: this CPU has no AVX-512F (use auto, avx2 or portable)"};
      }
      out.kernel = ProjectionKernel::kAvx512;
    }
    return out;
  }
};

// How to estimate the visual track: method, EM start and iterations, batch or streaming.
struct InversionFlags {
  std::string method = "hmmi", init = "audio";
  pipeline::EvaluationOptions options;
  CLI::Option* iterations = nullptr;
  CLI::Option* lag = nullptr;
  CLI::Option* smooth = nullptr;
  CLI::Option* history = nullptr;

  void add(CLI::App* command) {
    command->add_option("--method", method, "hmmi, viterbi or mmse")
        ->check(CLI::IsMember({"hmmi", "viterbi", "mmse"}))
        ->capture_default_str();
    command->add_option("--init", init, "HMMI start: audio (MMSE) or random (the paper)")
        ->check(CLI::IsMember({"audio", "random"}))
        ->capture_default_str();
    command->add_option("--seed", options.em.seed, "Seed of --init random")->capture_default_str();
    iterations = command->add_option("--iterations", options.em.max_iterations,
                                     "EM iterations at most (streaming: per window; default: the model's own, else 5)");
    command->add_flag("--streaming", options.streaming, "Fixed-lag streaming inversion (the live engine's)");
    lag = command->add_option("--lag", options.stream.lag_frames,
                              "Streaming lag L in frames (default: the model's own, else " +
                                  std::to_string(StreamingInversionOptions{}.lag_frames) + ")");
    smooth = command->add_option("--smooth", options.em.smoothing_sigma_frames,
                                 "HMMI: Gaussian smoothing of the estimated track, sigma in frames (0 = none; "
                                 "default: the model's own)")
                 ->check(CLI::Range(0.0, kMaxSmoothingSigmaFrames));
    history = command->add_option("--history", options.stream.history_frames,
                                  "Streaming history H in frames (default: the model's own, else " +
                                      std::to_string(StreamingInversionOptions{}.history_frames) + ")");
  }
  // The options for `model`: its own streaming lag, history, EM iterations and smoothing
  // where the flags did not set them.
  pipeline::EvaluationOptions resolve(const Model& model) const {
    pipeline::EvaluationOptions out = options;
    const auto unset = [](const CLI::Option* flag) { return !flag || flag->count() == 0; };
    const StreamingInversionOptions own = LipSyncEngineOptions::ForModel(model).inversion;
    if (unset(lag)) out.stream.lag_frames = own.lag_frames;
    if (unset(history)) out.stream.history_frames = own.history_frames;
    if (unset(iterations)) out.stream.em.max_iterations = own.em.max_iterations;
    if (unset(smooth)) out.em.smoothing_sigma_frames = own.em.smoothing_sigma_frames;
    out.method = check(parse_inversion_method(method));
    out.em.init = init == "random" ? InversionInit::kRandom : InversionInit::kAudio;
    // Streaming keeps the engine's own EM defaults (what the page runs) unless told otherwise.
    out.stream.em.init = out.em.init;
    out.stream.em.seed = out.em.seed;
    out.stream.em.smoothing_sigma_frames = out.em.smoothing_sigma_frames;
    if (iterations && iterations->count() > 0) out.stream.em.max_iterations = out.em.max_iterations;
    if (out.streaming && out.method != InversionMethod::kHmmi) throw CommandFailure{"--streaming works with --method hmmi only"};
    return out;
  }
};

}  // namespace avhmm::cli
