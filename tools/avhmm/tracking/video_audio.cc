#include "avhmm/tracking/video_audio.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "avhmm/io/run_program.h"

namespace avhmm::tracking {

Result<io::Audio> extract_audio(const std::string& video_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(video_path, ec)) return Status::Error(video_path + ": no such file");
  std::string temp = (std::filesystem::temp_directory_path() / "avhmm-audio-XXXXXX.wav").string();
  const int fd = mkstemps(temp.data(), 4);
  if (fd < 0) return Status::Error("cannot create a temporary file for the audio of " + video_path);
  close(fd);
  // 32-bit float PCM keeps whatever the stream holds; no -ar, so the rate stays native.
  const io::ProgramRun r = io::run_program({"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", video_path, "-map", "0:a:0", "-vn",
                           "-c:a", "pcm_f32le", "-f", "wav", temp});
  if (r.not_found || r.exit_code != 0) {
    std::filesystem::remove(temp, ec);
    if (r.not_found) return Status::Error("ffmpeg is not installed (Debian: apt-get install ffmpeg); it extracts the audio of " + video_path);
    if (r.stderr_text.find("matches no streams") != std::string::npos)
      return Status::Error(video_path + ": the video has no audio stream");
    return Status::Error(video_path + ": ffmpeg could not extract its audio: " + io::last_line(r.stderr_text));
  }
  auto audio = io::read_audio(temp);
  std::filesystem::remove(temp, ec);
  if (!audio.ok()) return Status::Error(video_path + ": its audio track: " + audio.message());
  return audio;
}

io::Audio fit_audio_to_frames(io::Audio audio, int frames, double frame_rate_hz, double* difference_s) {
  const size_t wanted = static_cast<size_t>(std::llround(frames / frame_rate_hz * audio.sample_rate_hz));
  if (difference_s) *difference_s = (static_cast<double>(audio.samples.size()) - wanted) / audio.sample_rate_hz;
  audio.samples.resize(wanted, 0.0f);
  return audio;
}

}  // namespace avhmm::tracking
