#include "avhmm/io/voice_bank.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "avhmm/io/audio_file.h"

namespace avhmm::io {
namespace fs = std::filesystem;

Result<VoiceBankFolder> VoiceBankFolder::Create(const std::string& dir, int max_voices) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error("voices " + dir + ": not a folder");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".wav" || ext == ".flac")) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  VoiceBankFolder bank;
  bank.dir_ = dir;
  std::set<std::string> speakers;
  for (const std::string& name : names) {
    const std::string speaker = name.substr(0, name.find_first_of("-_."));
    if (!speakers.insert(speaker).second) continue;
    bank.files_.push_back((fs::path(dir) / name).string());
    if (static_cast<int>(bank.files_.size()) >= max_voices) break;
  }
  if (bank.files_.empty()) return Status::Error("voices " + dir + ": no .wav or .flac files");
  return bank;
}

Result<const VoiceBank*> VoiceBankFolder::at_rate(double rate_hz) {
  const long key = std::lround(rate_hz);
  auto found = by_rate_.find(key);
  if (found != by_rate_.end()) return &found->second;
  VoiceBank voices;
  for (const std::string& file : files_) {
    auto audio = io::read_audio(file);
    if (!audio.ok()) return audio.status();
    if (audio->sample_rate_hz != rate_hz) {
      audio = io::resample(*audio, rate_hz);
      if (!audio.ok()) return audio.status();
    }
    voices.push_back(std::move(audio->samples));
  }
  return &by_rate_.emplace(key, std::move(voices)).first->second;
}

}  // namespace avhmm::io
