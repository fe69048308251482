// Batch HMM inversion throughput (not a test): for a model and a recording, the real-time
// factor of the front end, the per-utterance audio terms and 10 EM iterations, and the
// speed-up of the factorised inversion over a literal eq. (7) on the joint Gaussians,
// measured in the same run. Each timed part runs REPEATS times and the fastest run counts
// (the machine's other load only ever adds time); the median is printed beside it.
//
//   avhmm_inversion_bench MODEL.json IN.wav [EM_ITERATIONS=10] [LITERAL_SECONDS=20] [REPEATS=5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

#include "avhmm/inversion/invert_batch.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/model_file.h"
#include "avhmm/pipeline/audio_features.h"
#include "inversion/literal_inversion_support.h"

using Clock = std::chrono::steady_clock;

template <class F>
double seconds_of(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Timing {
  double fastest, median;
};

int repeats = 5;

template <class F>
Timing timing_of(F&& f) {
  std::vector<double> runs;
  for (int i = 0; i < repeats; ++i) runs.push_back(seconds_of(f));
  std::sort(runs.begin(), runs.end());
  return {runs.front(), runs[runs.size() / 2]};
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.json IN.wav [EM_ITERATIONS=10] [LITERAL_SECONDS=20, 0 skips] [REPEATS]\n", argv[0]);
    return 2;
  }
  const int iterations = argc > 3 ? std::atoi(argv[3]) : 10;
  const double literal_seconds = argc > 4 ? std::atof(argv[4]) : 20;
  repeats = std::max(1, argc > 5 ? std::atoi(argv[5]) : 5);
  auto model = avhmm::io::read_model_file(argv[1]);
  auto audio = avhmm::io::read_audio(argv[2]);
  if (!model.ok() || !audio.ok()) {
    std::fprintf(stderr, "%s\n", model.ok() ? audio.message().c_str() : model.message().c_str());
    return 1;
  }
  const double audio_s = audio->samples.size() / audio->sample_rate_hz;
  Eigen::MatrixXd observations;
  const Timing front = timing_of([&] {
    auto mfcc = avhmm::mfcc_at_rate(audio->samples.data(), audio->samples.size(), audio->sample_rate_hz, model->mfcc);
    observations = *avhmm::audio_observations(*mfcc, &*model->normalization, model->context);
  });
  const avhmm::ConditionalModel conditional = *avhmm::make_conditional_model(model->av);
  avhmm::AudioTerms terms;
  const Timing terms_t = timing_of([&] { terms = *avhmm::compute_audio_terms(conditional, observations); });
  // The same with each distance kernel this CPU has (full covariance only: diagonal models
  // take no kernel; wasm runs the portable one).
  std::vector<std::pair<avhmm::ProjectionKernel, Timing>> kernel_terms;
  const bool full = model->av.hmm.covariance_type == avhmm::CovarianceType::kFull;
  for (avhmm::ProjectionKernel kernel : full ? avhmm::supported_projection_kernels()
                                             : std::vector<avhmm::ProjectionKernel>{}) {
    kernel_terms.emplace_back(kernel, timing_of([&] { (void)avhmm::compute_audio_terms(conditional, observations, kernel); }));
  }
  avhmm::InversionOptions options;
  options.max_iterations = iterations;
  options.tolerance = -1;  // exactly `iterations` updates
  options.init = avhmm::InversionInit::kRandom;
  Eigen::MatrixXd initial = *avhmm::initial_visual_estimate(conditional, terms, options);
  avhmm::InversionResult result;
  const Timing em = timing_of([&] {
    result = *avhmm::invert_window(conditional, terms, 0, terms.num_frames(), conditional.initial, initial, options);
  });
  const double front_s = front.fastest, terms_s = terms_t.fastest, em_s = em.fastest;
  const double factorised_s = terms_s + em_s;

  // The literal oracle on the first LITERAL_SECONDS of audio, scaled to the whole.
  // LITERAL_SECONDS = 0 skips it (profiling the factorised path alone).
  const int frames = std::min<int>(terms.num_frames(), static_cast<int>(literal_seconds * model->mfcc.frame_rate_hz));
  const double literal_part_s = frames < 1 ? 0.0 : seconds_of([&] {
    avhmm::test::invert_literally(model->av, observations.topRows(frames), initial.topRows(frames), iterations);
  });
  const double literal_s = frames < 1 ? 0.0 : literal_part_s * terms.num_frames() / frames;

  const auto& hmm = model->av.hmm;
  std::printf("model: N=%d M=%d %s, D=%d (audio %d), tc=%d; audio %.1f s (%d frames); %d EM iterations\n",
              hmm.num_states(), hmm.num_mixtures(), hmm.covariance_type == avhmm::CovarianceType::kFull ? "full" : "diagonal",
              hmm.dim(), model->av.audio_dim, model->context, audio_s, terms.num_frames(), iterations);
  std::printf("fastest of %d runs (median in brackets)\n", repeats);
  std::printf("front end (MFCC + norm + stacking): %8.4f s  RTF %8.0f  (%.4f s)\n", front_s, audio_s / front_s, front.median);
  std::printf("audio terms (once per utterance):  %8.4f s                (%.4f s)\n", terms_s, terms_t.median);
  for (const auto& [kernel, t] : kernel_terms) {  // the line above is the fastest kernel's
    std::printf("  audio terms, %-8s kernel:       %8.4f s                (%.4f s)\n",
                avhmm::projection_kernel_name(kernel), t.fastest, t.median);
  }
  std::printf("EM, %2d iterations:                 %8.4f s                (%.4f s)\n", iterations, em_s, em.median);
  std::printf("inversion (terms + EM):            %8.4f s  RTF %8.0f\n", factorised_s, audio_s / factorised_s);
  std::printf("end to end (front end + inversion):%8.4f s  RTF %8.0f\n", front_s + factorised_s,
              audio_s / (front_s + factorised_s));
  if (frames > 0) {
    std::printf("literal eq. (7) (from %d frames):  %8.4f s  => factorised speed-up %.1fx\n", frames, literal_s,
                literal_s / factorised_s);
  }
  std::printf("TIMING impl=native audio_s=%.3f inversion_s=%.6f end_to_end_s=%.6f\n", audio_s, factorised_s,
              front_s + factorised_s);
  return 0;
}
