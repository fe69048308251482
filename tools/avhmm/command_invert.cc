// `avhmm invert MODEL IN.wav -o OUT.csv`: the visual track of a recording, estimated from
// its audio alone (HMM inversion or a baseline), optionally as marks, as a .fap stream and as
// ARKit blendshape / Oculus viseme weights (docs/blendshapes.md).
#include <cstdio>

#include "avhmm/corpus/corpus.h"
#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/fap_compute.h"
#include "avhmm/fap/visemes.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/io/model_file.h"
#include "avhmm/pipeline/evaluate.h"
#include "cli_options.h"
#include "commands.h"

namespace avhmm::cli {
namespace {

// The streaming path is the live engine itself, fed the file in 128-sample blocks (a Web
// Audio render quantum), so its output is what the page computes.
Eigen::MatrixXd invert_streaming(const Model& model, const io::Audio& audio, const StreamingInversionOptions& stream,
                                 double* latency_s) {
  LipSyncEngineOptions options;
  options.inversion = stream;
  options.compute_faps = false;
  auto engine = check(LipSyncEngine::Create(model, audio.sample_rate_hz, options));
  *latency_s = engine.latency_seconds();
  std::vector<Eigen::VectorXd> frames;
  auto collect = [&] {
    while (engine.frames_ready() > 0) frames.push_back(engine.take_frame().visual);
  };
  for (size_t i = 0; i < audio.samples.size(); i += 128) {
    check(engine.push(audio.samples.data() + i, std::min<size_t>(128, audio.samples.size() - i)));
    collect();
  }
  check(engine.finish());
  collect();
  Eigen::MatrixXd out(frames.size(), engine.visual_dim());
  for (size_t t = 0; t < frames.size(); ++t) out.row(t) = frames[t].transpose();
  return out;
}

// One row per frame: t_s, then one column per name (the weights of `weigh`).
template <size_t N, class Weigh>
io::CsvTable weights_table(const std::vector<FapValues>& faps, double frame_rate_hz,
                           const std::array<const char*, N>& names, Weigh weigh) {
  io::CsvTable table;
  table.header = {"t_s"};
  table.header.insert(table.header.end(), names.begin(), names.end());
  table.values.resize(static_cast<Eigen::Index>(faps.size()), static_cast<Eigen::Index>(N + 1));
  for (size_t t = 0; t < faps.size(); ++t) {
    const auto row = static_cast<Eigen::Index>(t);
    table.values(row, 0) = static_cast<double>(t) / frame_rate_hz;
    const std::array<double, N> w = weigh(faps[t]);
    for (size_t j = 0; j < N; ++j) table.values(row, static_cast<Eigen::Index>(j + 1)) = w[j];
  }
  return table;
}

}  // namespace

void add_invert_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("invert", "Estimate the visual track of a recording from its audio");
  struct Flags {
    std::string model, input, output, marks, fap, blendshapes, visemes;
    InversionFlags inversion;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("model", flags->model, "Model file NAME.json")->required();
  command->add_option("input", flags->input, "Audio file (WAV, FLAC, OGG; any rate; channels averaged)")->required();
  command->add_option("-o,--output", flags->output, "Visual parameters CSV: t_s,v1..vK")->required();
  command->add_option("--marks", flags->marks, "Also write the marks f_0 + U o (corpus marks CSV layout)");
  command->add_option("--fap", flags->fap, "Also write an MPEG-4 .fap stream (needs the model's FAP mapping)");
  command->add_option("--blendshapes", flags->blendshapes,
                      "Also write ARKit blendshape weights CSV: t_s + the 52 ARKit names (needs the FAP mapping)");
  command->add_option("--visemes", flags->visemes,
                      "Also write Oculus viseme weights CSV: t_s,sil,PP,…,ou (needs the FAP mapping)");
  flags->inversion.add(command);

  command->callback([flags] {
    const Model model = check(io::read_model_file(flags->model));
    const pipeline::EvaluationOptions options = flags->inversion.resolve(model);
    for (const auto& [flag, path] : {std::pair{"--fap", &flags->fap}, std::pair{"--blendshapes", &flags->blendshapes},
                                     std::pair{"--visemes", &flags->visemes}}) {
      if (!path->empty() && !model.fap) {
        throw CommandFailure{flags->model + " has no FAP mapping (its corpus had no lip feature points), so " + flag +
                             " cannot be written"};
      }
    }
    const io::Audio audio = check(io::read_audio(flags->input));
    Eigen::MatrixXd visual;
    if (options.streaming) {
      double latency_s = 0;
      visual = invert_streaming(model, audio, options.stream, &latency_s);
      std::fprintf(stderr, "streaming: lag %d frames, algorithmic latency %.0f ms\n", options.stream.lag_frames,
                   1000 * latency_s);
    } else {
      pipeline::EvaluationOptions batch = options;
      batch.compute_faps = false;  // --fap writes the quantised .fap text from the marks below
      visual = check(lip_sync_offline(model, audio.samples.data(), audio.samples.size(), audio.sample_rate_hz, batch)).visual;
    }
    if (!visual.allFinite()) throw CommandFailure{"the estimate has non-finite values (please report this with the input)"};
    const double frame_rate = model.mfcc.frame_rate_hz;
    io::CsvTable table;
    table.header = {"t_s"};
    for (int k = 0; k < visual.cols(); ++k) table.header.push_back("v" + std::to_string(k + 1));
    table.values.resize(visual.rows(), visual.cols() + 1);
    for (Eigen::Index t = 0; t < visual.rows(); ++t) table.values(t, 0) = static_cast<double>(t) / frame_rate;
    table.values.rightCols(visual.cols()) = visual;
    check(io::write_csv(flags->output, table));
    const Eigen::MatrixXd faces = reconstruct_faces(model.basis, visual);
    if (!flags->marks.empty()) check(corpus::write_marks(flags->marks, model.basis.marks, faces));
    if (!flags->fap.empty()) {
      const std::string stem = flags->input.substr(flags->input.find_last_of('/') + 1);
      const std::string text = check(marks_to_fap_text(*model.fap, faces, frame_rate, stem));
      check(io::write_file_atomic(flags->fap, text));
    }
    if (!flags->blendshapes.empty() || !flags->visemes.empty()) {
      // The real-valued FAPs of every frame (what the engine's frames carry), not the .fap's integers.
      std::vector<FapValues> faps;
      faps.reserve(static_cast<size_t>(faces.rows()));
      for (Eigen::Index t = 0; t < faces.rows(); ++t) faps.push_back(check(compute_faps(*model.fap, faces.row(t).transpose())));
      if (!flags->blendshapes.empty()) {
        check(io::write_csv(flags->blendshapes, weights_table(faps, frame_rate, arkit_blendshape_names(),
                                                              [](const FapValues& f) { return faps_to_blendshapes(f); })));
      }
      if (!flags->visemes.empty()) {
        check(io::write_csv(flags->visemes, weights_table(faps, frame_rate, viseme_names(),
                                                          [](const FapValues& f) { return faps_to_visemes(f); })));
      }
    }
    std::printf("wrote %s: %ld frames at %g fps (%s%s)\n", flags->output.c_str(), static_cast<long>(visual.rows()),
                frame_rate, flags->inversion.method.c_str(), options.streaming ? ", streaming" : "");
  });
}

}  // namespace avhmm::cli
