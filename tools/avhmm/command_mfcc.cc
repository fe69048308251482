// `avhmm mfcc`: the audio front end on a file — MFCC frames at the video frame rate,
// optionally stacked with ±tc context frames, as a CSV table.
//
//   avhmm mfcc IN.wav -o OUT.csv [--frame-rate 30] [--context TC] [--num-ceps 11] [--c0] ...
//
// IN is any file libsndfile reads (WAV, FLAC, OGG…), any rate, channels averaged. Row t is
// frame t, centred on t / frame_rate seconds (column t_s), so it lines up with video frame
// t. Columns: c1..cN (c0 first with --c0); with --context TC, every coefficient of every
// offset, frame-major: c1[t-TC], …, cN[t-TC], …, c1[t], …, cN[t+TC].
#include <iostream>

#include "avhmm/frontend/context.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "commands.h"
#include "option_flags.h"

namespace avhmm::cli {
namespace {

struct MfccArgs {
  std::string input, output;
  int context = 0;
  bool htk = false;
  MfccOptions options;
};

std::vector<std::string> column_names(const MfccOptions& o, int context) {
  std::vector<std::string> base;
  if (o.include_c0) base.push_back("c0");
  for (int k = 1; k <= o.num_ceps; ++k) base.push_back("c" + std::to_string(k));
  std::vector<std::string> names{"t_s"};
  if (context == 0) {
    names.insert(names.end(), base.begin(), base.end());
    return names;
  }
  for (int offset = -context; offset <= context; ++offset) {
    const std::string suffix = offset == 0 ? "[t]" : (offset < 0 ? "[t" : "[t+") + std::to_string(offset) + "]";
    for (const std::string& b : base) names.push_back(b + suffix);
  }
  return names;
}

void run(MfccArgs& args) {
  io::Audio audio = check(io::read_audio(args.input));
  MfccOptions& o = args.options;
  o.sample_rate_hz = audio.sample_rate_hz;
  if (args.htk) o.reference_sample_rate_hz = 0;
  Eigen::MatrixXd features = check(compute_mfcc(audio.samples.data(), audio.samples.size(), o));
  const Eigen::Index T = features.rows();
  if (args.context > 0) {
    Result<Eigen::MatrixXd> stacked = stack_context(features, args.context);
    if (!stacked.ok()) throw CommandFailure{args.input + ": " + stacked.message()};
    features = std::move(stacked).value();
  }
  io::CsvTable table;
  table.header = column_names(o, args.context);
  table.values.resize(T, features.cols() + 1);
  for (Eigen::Index t = 0; t < T; ++t) table.values(t, 0) = static_cast<double>(t) / o.frame_rate_hz;
  table.values.rightCols(features.cols()) = features;
  check(io::write_csv(args.output, table));
  std::cerr << "avhmm mfcc: " << T << " frames x " << features.cols() << " values ("
            << audio.samples.size() / audio.sample_rate_hz << " s at " << audio.sample_rate_hz << " Hz) -> "
            << args.output << "\n";
}

}  // namespace

void add_mfcc_command(CLI::App& app) {
  auto args = std::make_shared<MfccArgs>();
  MfccOptions& o = args->options;
  CLI::App* c = app.add_subcommand("mfcc", "MFCC frames at the video frame rate (optionally ±tc context) as CSV");
  c->add_option("input", args->input, "Audio file (WAV, FLAC, …; any rate; channels averaged)")->required();
  c->add_option("-o,--output", args->output, "Output CSV: t_s, then the coefficients")->required();
  c->add_option("--context", args->context, "Stack ±TC neighbouring frames (edges replicated); 0 = none")
      ->capture_default_str();
  // One flag per MfccOptions field that has one (MfccOptions::Fields: --frame-rate, --num-ceps,
  // --c0, --high-freq, --window, …); the rate is the file's.
  add_field_flags(c, o);
  c->add_flag("--htk", args->htk,
              "Plain HTK at the input rate (time-domain pre-emphasis, no rate rescaling) instead of the "
              "rate-independent default");
  c->callback([args] { run(*args); });
}

}  // namespace avhmm::cli
