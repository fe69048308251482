#include "avhmm/io/audio_file.h"

#include <sndfile.h>
#include <soxr.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "avhmm/io/atomic_file.h"

namespace avhmm::io {

Result<Audio> read_audio(const std::string& path) {
  SF_INFO info;
  std::memset(&info, 0, sizeof(info));
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  if (!file) return Status::Error("cannot read audio " + path + ": " + sf_strerror(nullptr));
  if (info.channels <= 0 || info.samplerate <= 0) {
    sf_close(file);
    return Status::Error("cannot read audio " + path + ": no channels or no sample rate in its header");
  }
  if (info.frames <= 0) {
    sf_close(file);
    return Status::Error("audio " + path + " has no samples (zero-length or truncated header)");
  }
  // libsndfile silently reads what a cut-off file still holds; its log says so for a data
  // chunk larger than the file ("data : N (should be M)"). Streamed WAVs that declare 0 or
  // the 32-bit maximum are not truncated, only unsized.
  {
    char log[4096] = {0};
    sf_command(file, SFC_GET_LOG_INFO, log, sizeof(log) - 1);
    const char* data = std::strstr(log, "\ndata : ");
    long long declared = 0, actual = 0;
    if (data && std::sscanf(data, "\ndata : %lld (should be %lld)", &declared, &actual) == 2 && declared > 0 &&
        declared < 0x7FFFF000LL && actual < declared) {
      sf_close(file);
      return Status::Error("audio " + path + " is truncated: its data chunk declares " + std::to_string(declared) +
                           " bytes, the file holds " + std::to_string(actual));
    }
  }
  std::vector<float> interleaved(static_cast<size_t>(info.frames) * info.channels);
  const sf_count_t got = sf_readf_float(file, interleaved.data(), info.frames);
  sf_close(file);
  if (got < info.frames) {
    return Status::Error("audio " + path + " is truncated: its header promises " + std::to_string(info.frames) +
                         " frames, the file holds " + std::to_string(got));
  }
  Audio audio;
  audio.sample_rate_hz = info.samplerate;
  audio.samples.resize(static_cast<size_t>(info.frames));
  for (sf_count_t i = 0; i < info.frames; ++i) {
    double sum = 0;
    for (int c = 0; c < info.channels; ++c) sum += interleaved[i * info.channels + c];
    const float value = static_cast<float>(sum / info.channels);
    if (!std::isfinite(value)) {
      return Status::Error("audio " + path + " has a non-finite sample at frame " + std::to_string(i));
    }
    audio.samples[i] = value;
  }
  return audio;
}

namespace {

// libsndfile virtual I/O into a string, so the WAV bytes can be written atomically.
struct MemoryFile {
  std::string bytes;
  sf_count_t position = 0;
};
sf_count_t vio_length(void* user) { return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes.size()); }
sf_count_t vio_seek(sf_count_t offset, int whence, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  const sf_count_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? f->position : vio_length(user);
  f->position = base + offset;
  return f->position;
}
sf_count_t vio_read(void* ptr, sf_count_t count, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  const sf_count_t n = std::max<sf_count_t>(0, std::min<sf_count_t>(count, vio_length(user) - f->position));
  std::memcpy(ptr, f->bytes.data() + f->position, static_cast<size_t>(n));
  f->position += n;
  return n;
}
sf_count_t vio_write(const void* ptr, sf_count_t count, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  if (static_cast<size_t>(f->position + count) > f->bytes.size()) f->bytes.resize(static_cast<size_t>(f->position + count));
  std::memcpy(f->bytes.data() + f->position, ptr, static_cast<size_t>(count));
  f->position += count;
  return count;
}
sf_count_t vio_tell(void* user) { return static_cast<MemoryFile*>(user)->position; }

}  // namespace

Status write_wav(const std::string& path, const Audio& audio) {
  if (audio.sample_rate_hz <= 0 || audio.sample_rate_hz != std::floor(audio.sample_rate_hz)) {
    return Status::Error("cannot write " + path + ": sample rate " + std::to_string(audio.sample_rate_hz) +
                         " Hz is not a positive whole number");
  }
  SF_INFO info;
  std::memset(&info, 0, sizeof(info));
  info.samplerate = static_cast<int>(audio.sample_rate_hz);
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SF_VIRTUAL_IO vio{vio_length, vio_seek, vio_read, vio_write, vio_tell};
  MemoryFile memory;
  SNDFILE* file = sf_open_virtual(&vio, SFM_WRITE, &info, &memory);
  if (!file) return Status::Error("cannot encode " + path + ": " + sf_strerror(nullptr));
  // Clip, then round to int16 ourselves: libsndfile's float→int conversion is not documented
  // as deterministic across versions, and the corpus generator promises identical bytes.
  std::vector<short> pcm(audio.samples.size());
  for (size_t i = 0; i < pcm.size(); ++i) {
    const double clipped = std::fmax(-1.0, std::fmin(1.0, static_cast<double>(audio.samples[i])));
    pcm[i] = static_cast<short>(std::lround(clipped * 32767.0));
  }
  sf_write_short(file, pcm.data(), static_cast<sf_count_t>(pcm.size()));
  sf_close(file);
  return write_file_atomic(path, memory.bytes);
}

Result<Audio> resample(const Audio& audio, double target_rate_hz) {
  if (target_rate_hz <= 0) return Status::Error("resample: target rate must be positive");
  if (audio.sample_rate_hz == target_rate_hz) return audio;
  const size_t out_length = static_cast<size_t>(
      std::llround(static_cast<double>(audio.samples.size()) * target_rate_hz / audio.sample_rate_hz));
  Audio out;
  out.sample_rate_hz = target_rate_hz;
  out.samples.resize(out_length);
  const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
  const soxr_quality_spec_t quality = soxr_quality_spec(SOXR_HQ, 0);
  size_t done = 0;
  const soxr_error_t error = soxr_oneshot(audio.sample_rate_hz, target_rate_hz, 1, audio.samples.data(),
                                          audio.samples.size(), nullptr, out.samples.data(), out_length, &done,
                                          &io, &quality, nullptr);
  if (error) return Status::Error(std::string("resample: soxr failed: ") + error);
  out.samples.resize(done);
  return out;
}

}  // namespace avhmm::io
