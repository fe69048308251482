// Embedding example: a WAV file → one line of MPEG-4 FAPs per video frame, with the avhmm
// core as a library (find_package(avhmm), target avhmm::core; examples/CMakeLists.txt).
//
//   wav_to_faps MODEL.json SPEECH.wav     (MODEL.bin beside MODEL.json; 16-bit PCM or
//                                          float WAV, any rate; channels are averaged)
// Prints "t_s open_jaw lower_t_midlip raise_b_midlip …" for the FAPs the model drives.
// The core does no file I/O, so reading the files is this program's job.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "avhmm/avhmm.h"

namespace {

bool read_bytes(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

// RIFF/WAVE with a "fmt " chunk (PCM 16-bit = 1, float 32-bit = 3) and a "data" chunk.
bool parse_wav(const std::string& bytes, std::vector<float>* samples, double* rate, std::string* error) {
  auto u16 = [&](size_t at) { return static_cast<uint32_t>(static_cast<uint8_t>(bytes[at]) | static_cast<uint8_t>(bytes[at + 1]) << 8); };
  auto u32 = [&](size_t at) { return u16(at) | u16(at + 2) << 16; };
  if (bytes.size() < 12 || bytes.compare(0, 4, "RIFF") != 0 || bytes.compare(8, 4, "WAVE") != 0) {
    *error = "not a RIFF/WAVE file";
    return false;
  }
  uint32_t format = 0, channels = 0, bits = 0;
  for (size_t at = 12; at + 8 <= bytes.size();) {
    const std::string id = bytes.substr(at, 4);
    const uint32_t size = u32(at + 4);
    const size_t body = at + 8;
    if (body + size > bytes.size()) break;
    if (id == "fmt " && size >= 16) {
      format = u16(body);
      channels = u16(body + 2);
      *rate = u32(body + 4);
      bits = u16(body + 14);
    } else if (id == "data") {
      if (channels == 0 || !((format == 1 && bits == 16) || (format == 3 && bits == 32))) {
        *error = "expected 16-bit PCM or 32-bit float samples after a fmt chunk";
        return false;
      }
      const size_t width = bits / 8, frames = size / (width * channels);
      samples->resize(frames);
      for (size_t f = 0; f < frames; ++f) {
        double sum = 0;
        for (uint32_t c = 0; c < channels; ++c) {
          const size_t p = body + (f * channels + c) * width;
          if (format == 1) {
            sum += static_cast<int16_t>(u16(p)) / 32768.0;
          } else {
            float v;
            std::memcpy(&v, bytes.data() + p, 4);
            sum += v;
          }
        }
        (*samples)[f] = static_cast<float>(sum / channels);
      }
      return true;
    }
    at = body + size + (size & 1);
  }
  *error = "no data chunk";
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MODEL.json SPEECH.wav\n", argv[0]);
    return 2;
  }
  const std::string json_path = argv[1];
  const std::string bin_path = json_path.substr(0, json_path.rfind('.')) + ".bin";
  std::string json, blob, wav, error;
  if (!read_bytes(json_path, &json) || !read_bytes(bin_path, &blob)) {
    std::fprintf(stderr, "%s: cannot read it or %s\n", json_path.c_str(), bin_path.c_str());
    return 1;
  }
  avhmm::Result<avhmm::Model> model = avhmm::load_model(json, blob);
  if (!model.ok()) {
    std::fprintf(stderr, "%s: %s\n", json_path.c_str(), model.message().c_str());
    return 1;
  }
  std::vector<float> samples;
  double rate = 0;
  if (!read_bytes(argv[2], &wav) || !parse_wav(wav, &samples, &rate, &error)) {
    std::fprintf(stderr, "%s: %s\n", argv[2], error.empty() ? "cannot read it" : error.c_str());
    return 1;
  }
  const auto options = avhmm::OfflineLipSyncOptions::ForModel(*model);
  auto frames = avhmm::lip_sync_offline(*model, samples.data(), samples.size(), rate, options);
  if (!frames.ok()) {
    std::fprintf(stderr, "%s: %s\n", argv[2], frames.message().c_str());
    return 1;
  }
  if (frames->faps.empty()) {
    std::fprintf(stderr, "%s has no FAP mapping\n", json_path.c_str());
    return 1;
  }
  std::printf("t_s");
  for (const avhmm::FapInfo& fap : avhmm::supported_faps())
    if (frames->faps.front().has(fap.id)) std::printf(" %s", fap.name);
  std::printf("\n");
  for (size_t t = 0; t < frames->faps.size(); ++t) {
    std::printf("%.3f", t / frames->frame_rate_hz);
    for (const avhmm::FapInfo& fap : avhmm::supported_faps())
      if (frames->faps[t].has(fap.id)) std::printf(" %.1f", frames->faps[t].get(fap.id));
    std::printf("\n");
  }
  return 0;
}
