// `avhmm map MODEL SPEECH_DIR -o MODEL2`: fit the model's noisy → clean feature mapping
// (core/avhmm/frontend/feature_mapping.h) on speech heard clean and under acoustic
// conditions (augment/parallel_features.h). Only the front end changes: the AV-HMM, trained
// on clean speech, keeps its states, and inversion sees features with the noise taken out.
// The speech needs no marks, so many speakers can teach the mapping (docs/robustness.md).
//
//   avhmm map models/default.json ../shared/data/speech_multi/librispeech -o OUT.json
//       [--augment every-room] --voices ../shared/data/speech_multi/librispeech
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "avhmm/augment/parallel_features.h"
#include "avhmm/frontend/feature_mapping.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/model_file.h"
#include "avhmm/io/voice_bank.h"
#include "commands.h"

namespace avhmm::cli {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> audio_files(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw CommandFailure{dir + ": not a folder (expected speech .wav/.flac files)"};
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".wav" || ext == ".flac")) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw CommandFailure{dir + ": no .wav or .flac files"};
  return files;
}

}  // namespace

void add_map_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("map", "Fit a model's noisy-to-clean feature mapping on speech (no marks needed)");
  struct Flags {
    std::string model, speech, output, augment = "every-room", voices, notice;
    FeatureMappingOptions mapping;
    std::vector<double> rates;
    int max_files = 0;
    std::uint64_t seed = 1;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  command->add_option("model", flags->model, "Model file NAME.json")->required();
  command->add_option("speech", flags->speech, "Folder of speech recordings (.wav/.flac), any speakers")->required();
  command->add_option("-o,--output", flags->output, "The model with its mapping, NAME.json")->required();
  command->add_option("--augment", flags->augment, "Conditions of the copies (as train --augment), one copy each")
      ->capture_default_str();
  command->add_option("--voices", flags->voices, "Folder of other talkers' speech for babble");
  command->add_option("--components", flags->mapping.components, "Mixture components K")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  command->add_option("--iterations", flags->mapping.iterations, "EM iterations of the mixture")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  command->add_option("--offset-prior", flags->mapping.offset_prior_frames,
                      "Frames of prior weight shrinking each component's correction to 0")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  command->add_option("--rates", flags->rates, "Also a copy of each file resampled to each of these rates (Hz), e.g. 8000");
  command->add_option("--max-files", flags->max_files, "Use at most this many speech files (0: all)")
      ->check(CLI::Range(0, 1 << 30));
  command->add_option("--seed", flags->seed, "Seed of the copies and of the mixture's start")->capture_default_str();
  command->add_option("--notice", flags->notice, "Attribution of the speech, appended to the model's notice");
  command->add_flag("--quiet,-q", flags->quiet, "No progress on stderr");

  command->callback([flags] {
    Model model = check(io::read_model_file(flags->model));
    std::vector<std::string> files = audio_files(flags->speech);
    if (flags->max_files > 0 && static_cast<int>(files.size()) > flags->max_files) files.resize(flags->max_files);
    ParallelFeatureOptions options;
    options.conditions = check(parse_condition_ranges(flags->augment));
    options.seed = flags->seed;
    options.resampled_hz = flags->rates;
    flags->mapping.seed = flags->seed;
    std::vector<std::vector<float>> speech;
    double rate = 0;
    double seconds = 0;
    for (const std::string& file : files) {
      io::Audio audio = check(io::read_audio(file));
      if (rate == 0) rate = audio.sample_rate_hz;
      if (audio.sample_rate_hz != rate) audio = check(io::resample(audio, rate));
      seconds += audio.samples.size() / rate;
      speech.push_back(std::move(audio.samples));
    }
    const VoiceBank* voices = nullptr;
    std::optional<io::VoiceBankFolder> bank;
    if (needs_voices(options.conditions)) {
      if (flags->voices.empty()) throw CommandFailure{"--augment '" + flags->augment + "' has babble, expected --voices DIR"};
      bank = check(io::VoiceBankFolder::Create(flags->voices));
      voices = check(bank->at_rate(rate));
    }
    const bool quiet = flags->quiet;
    const ParallelFeatures pairs = check(parallel_features(
        speech, rate, model.mfcc, model.normalization ? &*model.normalization : nullptr, options, voices,
        [quiet](int done, int total) {
          if (!quiet && (done % 50 == 0 || done == total)) std::fprintf(stderr, "copies: %d / %d utterances\n", done, total);
        }));
    if (!quiet) std::fprintf(stderr, "fitting %d components on %zu sequences\n", flags->mapping.components, pairs.noisy.size());
    model.mapping = check(fit_feature_mapping(pairs.noisy, pairs.clean, flags->mapping));
    model.provenance.corpus += " + feature mapping (" + std::to_string(flags->mapping.components) + " components) on " +
                               std::to_string(files.size()) + " files of " + flags->speech + " under " + flags->augment;
    if (!flags->notice.empty())
      model.provenance.notice += (model.provenance.notice.empty() ? "" : " ") + flags->notice;
    check(io::write_model_file(flags->output, model));
    std::printf("wrote %s: feature mapping of %d components fitted on %zu files (%.1f min) under %s\n",
                flags->output.c_str(), flags->mapping.components, files.size(), seconds / 60, flags->augment.c_str());
  });
}

}  // namespace avhmm::cli
