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

namespace avhmm::cli {
namespace {

struct MfccArgs {
  std::string input, output;
  int context = 0;
  std::string window = "hamming";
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
  o.window_type = args.window == "hann" ? WindowType::kHann : WindowType::kHamming;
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
  c->add_option("--frame-rate", o.frame_rate_hz, "Frames per second = the video frame rate")->capture_default_str();
  c->add_option("--context", args->context, "Stack ±TC neighbouring frames (edges replicated); 0 = none")
      ->capture_default_str();
  c->add_option("--num-ceps", o.num_ceps, "Cepstra c1..cN")->capture_default_str();
  c->add_flag("--c0", o.include_c0, "Also output c0 (first column)");
  c->add_option("--num-mel-bins", o.num_mel_bins, "Triangular mel filters")->capture_default_str();
  c->add_option("--low-freq", o.low_freq_hz, "Lower band edge, Hz")->capture_default_str();
  c->add_option("--high-freq", o.high_freq_hz, "Upper band edge, Hz (at most half the sample rate)")
      ->capture_default_str();
  c->add_option("--preemphasis", o.preemphasis, "Pre-emphasis coefficient (at 11025 Hz unless --htk)")
      ->capture_default_str();
  c->add_option("--lifter", o.lifter, "Cepstral lifter L; 0 = off (HTK: 22)")->capture_default_str();
  c->add_option("--window-s", o.window_length_s, "Window length in seconds; 0 = two hops")->capture_default_str();
  c->add_option("--window", args->window, "Window shape")->check(CLI::IsMember({"hamming", "hann"}))
      ->capture_default_str();
  c->add_option("--fft-length", o.fft_length, "FFT size; 0 = next power of two >= the window")->capture_default_str();
  c->add_flag("--power", o.use_power, "Filterbank on |X|^2 instead of |X|");
  c->add_flag("--htk", args->htk,
              "Plain HTK at the input rate (time-domain pre-emphasis, no rate rescaling) instead of the "
              "rate-independent default");
  c->add_option("--dither", o.dither, "Gaussian dither std (int16 units); 0 = off")->capture_default_str();
  c->add_option("--dither-seed", o.dither_seed, "Dither seed")->capture_default_str();
  c->callback([args] { run(*args); });
}

}  // namespace avhmm::cli
