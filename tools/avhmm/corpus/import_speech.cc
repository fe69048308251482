// Speech-only folders → an audio-only corpus (for stage 2, `avhmm adapt`): every audio file
// libsndfile reads (ID.wav, ID.flac, …) in the given folders, speakers from the file names.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>

#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

bool is_audio_file(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".wav", ".flac", ".ogg", ".aiff", ".aif"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return kExtensions.count(ext) > 0;
}

// LibriSpeech "SPEAKER-CHAPTER-UTT", speechocean762 "SSSSUUUUUUUUU" (4-digit speaker), else
// the part before the first '_' or '-'.
std::string speaker_of(const std::string& id) {
  const size_t dash = id.find('-');
  if (dash != std::string::npos) return id.substr(0, dash);
  const size_t underscore = id.find('_');
  if (underscore != std::string::npos) return id.substr(0, underscore);
  if (id.size() == 13 && std::all_of(id.begin(), id.end(), ::isdigit)) return id.substr(0, 4);
  return id;
}

}  // namespace

Status import_speech(const std::vector<std::string>& dirs, const std::string& out, bool overwrite,
                     const SpeechImportOptions& options, ImportReport* report) {
  if (dirs.empty()) return Status::Error("no source folder given");
  if (!(options.frame_rate_hz > 0)) return Status::Error("--frame-rate must be > 0");
  std::vector<std::pair<std::string, fs::path>> files;  // (id, path), ids unique
  std::set<std::string> ids;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return Status::Error(dir + " is not a folder");
    std::vector<fs::path> found;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && is_audio_file(entry.path())) found.push_back(entry.path());
    if (found.empty()) return Status::Error(dir + " has no audio files (.wav, .flac, .ogg, .aiff)");
    std::sort(found.begin(), found.end());
    for (const fs::path& p : found) {
      const std::string id = p.stem().string();
      if (!ids.insert(id).second) return Status::Error(p.string() + ": utterance id " + id + " appears twice");
      files.emplace_back(id, p);
    }
  }
  std::sort(files.begin(), files.end());
  CorpusInfo info;
  info.name = options.name;
  info.frame_rate_hz = options.frame_rate_hz;
  info.audio_only = true;
  info.source = options.source;
  info.licence = options.licence;
  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  ImportReport local;
  std::set<std::string> speakers;
  for (size_t i = 0; i < files.size(); ++i) {
    auto audio = io::read_audio(files[i].second.string());
    if (!audio.ok()) return audio.status();
    UtteranceInfo ui;
    ui.id = files[i].first;
    ui.speaker = speaker_of(ui.id);
    speakers.insert(ui.speaker);
    AVHMM_RETURN_IF_ERROR(writer->add(ui, *audio, MarkLayout{}, Eigen::MatrixXd(), true));
    info.utterances.push_back(std::move(ui));
    local.utterances++;
    if ((i + 1) % 100 == 0 || i + 1 == files.size())
      std::cerr << "speech: " << (i + 1) << "/" << files.size() << " files\r" << std::flush;
  }
  std::cerr << "\n";
  local.notes.push_back(std::to_string(speakers.size()) + " speakers");
  AVHMM_RETURN_IF_ERROR(writer->finish(info));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
