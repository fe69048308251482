// `avhmm degrade`: a corpus (or one audio file) as heard under acoustic conditions — noise,
// other talkers, a room, a codec, a band limit or a lower rate — for measuring how a model
// holds up outside the studio (docs/robustness.md). The marks are copied unchanged, so
// `avhmm eval MODEL OUT --opening` scores the same faces against the degraded sound.
//
//   avhmm degrade CORPUS -o OUT --condition babble:10 --voices DIR [--seed 1] [--force]
//   avhmm degrade IN.wav -o OUT.wav --condition room:0.5,mp3:24
//
// --condition is a chain applied left to right: the core's conditions (augment/condition.h:
// clean, pink:SNR, babble:SNR[:TALKERS], room:RT60[:DRR], phone, band:LOW-HIGH, gain:DB,
// dc:OFFSET) and two that need programs: mp3:KBPS / opus:KBPS (a round trip through
// ffmpeg) and rate:HZ (resampled with soxr; the written WAV has that rate). Each utterance
// draws its noise and room from --seed and its id, so a copy is the same on every run.
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <iostream>

#include "avhmm/augment/condition.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/run_program.h"
#include "avhmm/io/voice_bank.h"
#include "commands.h"

namespace avhmm::cli {
namespace {
namespace fs = std::filesystem;

struct DegradeArgs {
  std::string input, output, condition, voices;
  std::uint64_t seed = 1;
  bool force = false;
};

// One link of the chain: a core condition, a codec round trip or a rate.
struct Step {
  AcousticCondition condition;
  std::string codec;  // "mp3" | "opus" | ""
  int kbps = 0;
  double rate_hz = 0;
  std::string text;
};

std::vector<Step> parse_chain(const std::string& text) {
  std::vector<Step> steps;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    Step step;
    step.text = part;
    const size_t colon = part.find(':');
    const std::string kind = part.substr(0, colon);
    const std::string value = colon == std::string::npos ? "" : part.substr(colon + 1);
    const auto whole = [&](const std::string& what, double low, double high) {
      try {
        size_t used = 0;
        const double v = std::stod(value, &used);
        if (used == value.size() && v >= low && v <= high) return v;
      } catch (const std::exception&) {
      }
      throw CommandFailure{"--condition '" + part + "': " + what + " expected in " + std::to_string(static_cast<long>(low)) +
                           ".." + std::to_string(static_cast<long>(high))};
    };
    if (kind == "mp3" || kind == "opus") {
      step.codec = kind;
      step.kbps = static_cast<int>(whole("a bit rate in kbit/s", 6, 320));
    } else if (kind == "rate") {
      step.rate_hz = whole("a sample rate in Hz", 4000, 96000);
    } else {
      auto condition = parse_condition(part);
      if (!condition.ok())
        throw CommandFailure{"--condition: " + condition.message() + "; or mp3:KBPS, opus:KBPS, rate:HZ"};
      step.condition = *condition;
    }
    steps.push_back(step);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return steps;
}

// A round trip through ffmpeg's encoder and decoder at the audio's own rate.
io::Audio codec_round_trip(const io::Audio& audio, const std::string& codec, int kbps, const std::string& what) {
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = (dir / ("avhmm-degrade-" + std::to_string(::getpid()))).string();
  const std::string wav = stem + ".wav", coded = stem + (codec == "mp3" ? ".mp3" : ".opus"), back = stem + ".back.wav";
  check(io::write_wav(wav, audio));
  const std::string rate = std::to_string(static_cast<long>(audio.sample_rate_hz));
  const std::vector<std::vector<std::string>> runs = {
      {"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", wav, "-c:a", codec == "mp3" ? "libmp3lame" : "libopus", "-b:a",
       std::to_string(kbps) + "k", "-map_metadata", "-1", coded},
      {"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", coded, "-ac", "1", "-ar", rate, "-c:a", "pcm_s16le", "-bitexact", back}};
  for (const auto& args : runs) {
    const io::ProgramRun r = io::run_program(args);
    if (r.not_found) throw CommandFailure{"ffmpeg is not installed (Debian: apt-get install ffmpeg); --condition " + codec + " needs it"};
    if (r.exit_code != 0) throw CommandFailure{what + ": ffmpeg " + codec + " round trip failed: " + io::last_line(r.stderr_text)};
  }
  io::Audio out = check(io::read_audio(back));
  std::error_code ec;
  for (const std::string& f : {wav, coded, back}) fs::remove(f, ec);
  // Encoders add priming samples at the start (and padding at the end); the decoder here
  // removes the priming, so the sound stays aligned; the length is made the input's again.
  out.samples.resize(audio.samples.size(), 0.0f);
  return out;
}

std::uint64_t utterance_seed(std::uint64_t seed, const std::string& id) {
  std::uint64_t h = 1469598103934665603ull ^ seed;  // FNV-1a over the id, keyed by the seed
  for (unsigned char c : id) h = (h ^ c) * 1099511628211ull;
  return h;
}

io::Audio degrade(const io::Audio& in, const std::vector<Step>& steps, std::uint64_t seed,
                  io::VoiceBankFolder* voices, const std::string& what) {
  io::Audio audio = in;
  for (size_t i = 0; i < steps.size(); ++i) {
    const Step& step = steps[i];
    if (!step.codec.empty()) {
      audio = codec_round_trip(audio, step.codec, step.kbps, what);
    } else if (step.rate_hz > 0) {
      audio = check(io::resample(audio, step.rate_hz));
    } else {
      const VoiceBank* bank = nullptr;
      if (step.condition.kind == ConditionKind::kBabble) {
        if (!voices) throw CommandFailure{"--condition " + step.text + " needs --voices DIR (a folder of other talkers' speech)"};
        bank = check(voices->at_rate(audio.sample_rate_hz));
      }
      auto y = apply_condition(audio.samples, audio.sample_rate_hz, step.condition, seed + 7919 * i, bank);
      if (!y.ok()) throw CommandFailure{what + ": " + y.message()};
      audio.samples = std::move(*y);
    }
  }
  return audio;
}

void run(const DegradeArgs& args) {
  const std::vector<Step> steps = parse_chain(args.condition);
  std::optional<io::VoiceBankFolder> voices;
  if (!args.voices.empty()) voices = check(io::VoiceBankFolder::Create(args.voices));
  io::VoiceBankFolder* bank = voices ? &*voices : nullptr;
  std::error_code ec;
  if (!fs::is_directory(args.input, ec)) {  // one file
    const io::Audio audio = check(io::read_audio(args.input));
    check(io::write_wav(args.output, degrade(audio, steps, utterance_seed(args.seed, fs::path(args.input).stem().string()), bank, args.input)));
    return;
  }
  const corpus::CorpusInfo info = check(corpus::read_corpus_info(args.input));
  if (fs::exists(args.output, ec) && !args.force) throw CommandFailure{args.output + " exists; give --force to replace it"};
  fs::create_directories(args.output, ec);
  if (ec) throw CommandFailure{args.output + ": cannot create the folder: " + ec.message()};
  corpus::CorpusInfo out = info;
  out.name = info.name + " (" + args.condition + ")";
  out.source = info.source + "; degraded by avhmm degrade --condition " + args.condition + " --seed " + std::to_string(args.seed) +
               (args.voices.empty() ? "" : " --voices " + args.voices);
  int done = 0;
  for (const corpus::UtteranceInfo& u : info.utterances) {
    const std::string wav = corpus::wav_path(args.input, u.id);
    const io::Audio audio = check(io::read_audio(wav));
    check(io::write_wav(corpus::wav_path(args.output, u.id), degrade(audio, steps, utterance_seed(args.seed, u.id), bank, wav)));
    for (const std::string& extra : {corpus::marks_path(args.input, u.id), (fs::path(args.input) / (u.id + ".phones.lab")).string()}) {
      if (!fs::exists(extra, ec)) continue;
      fs::copy_file(extra, fs::path(args.output) / fs::path(extra).filename(), fs::copy_options::overwrite_existing, ec);
      if (ec) throw CommandFailure{extra + ": cannot copy: " + ec.message()};
    }
    if (++done % 50 == 0) std::cerr << "degrade: " << done << "/" << info.utterances.size() << " utterances\n";
  }
  check(corpus::write_corpus_info(args.output, out));
  std::cout << "degrade: " << info.utterances.size() << " utterances of " << args.input << " under " << args.condition << " → "
            << args.output << "\n";
}

}  // namespace

void add_degrade_command(CLI::App& app) {
  auto args = std::make_shared<DegradeArgs>();
  CLI::App* command = app.add_subcommand("degrade", "A corpus or audio file under noise, babble, a room, a codec or a band limit");
  command->add_option("input", args->input, "Corpus folder, or one audio file")->required();
  command->add_option("-o,--output", args->output, "Output corpus folder (marks copied) or WAV file")->required();
  command->add_option("--condition", args->condition,
                      "Chain, left to right: clean, pink:SNR, babble:SNR[:TALKERS], room:RT60[:DRR], phone, band:LOW-HIGH, "
                      "gain:DB, dc:OFFSET, mp3:KBPS, opus:KBPS, rate:HZ")
      ->required();
  command->add_option("--voices", args->voices, "Folder of other talkers' speech (.wav/.flac) for babble");
  command->add_option("--seed", args->seed, "Seed of the noise and rooms (with each utterance's id)")->capture_default_str();
  command->add_flag("--force", args->force, "Replace an existing output folder's files");
  command->callback([args] { run(*args); });
}

}  // namespace avhmm::cli
