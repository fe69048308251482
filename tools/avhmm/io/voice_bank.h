// The voices babble is made of, read from a folder of speech recordings (e.g. a LibriSpeech
// or speechocean762 folder): at most one file per speaker (the file name up to its first
// '-' or '_'), in name order, resampled to the rate of the audio they will be mixed into.
#pragma once

#include <map>
#include <string>

#include "avhmm/augment/condition.h"
#include "avhmm/common/result.h"

namespace avhmm::io {

class VoiceBankFolder {
 public:
  // Lists DIR's *.wav/*.flac files (not recursive); fails when there are none.
  static Result<VoiceBankFolder> Create(const std::string& dir, int max_voices = 64);

  // The bank at `rate_hz`, read and resampled on first use, then kept.
  Result<const VoiceBank*> at_rate(double rate_hz);

  const std::string& dir() const { return dir_; }
  int size() const { return static_cast<int>(files_.size()); }

 private:
  std::string dir_;
  std::vector<std::string> files_;
  std::map<long, VoiceBank> by_rate_;
};

}  // namespace avhmm::io
