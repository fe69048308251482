#include "avhmm/tracking/video_audio.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace avhmm::tracking {

namespace {

// Runs argv (no shell), returning its exit status and what it wrote to stderr.
struct RunResult {
  int status = -1;
  bool not_found = false;
  std::string stderr_text;
};

RunResult run(const std::vector<std::string>& args) {
  RunResult out;
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return out;
  const pid_t pid = fork();
  if (pid < 0) {
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    return out;
  }
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_RDWR);
    dup2(null_fd, 0);
    dup2(null_fd, 1);
    dup2(pipe_fd[1], 2);
    close(pipe_fd[0]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  char buffer[512];
  ssize_t n;
  while ((n = read(pipe_fd[0], buffer, sizeof(buffer))) > 0) out.stderr_text.append(buffer, n);
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  out.not_found = out.status == 127 && out.stderr_text.empty();
  return out;
}

}  // namespace

Result<io::Audio> extract_audio(const std::string& video_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(video_path, ec)) return Status::Error(video_path + ": no such file");
  std::string temp = (std::filesystem::temp_directory_path() / "avhmm-audio-XXXXXX.wav").string();
  const int fd = mkstemps(temp.data(), 4);
  if (fd < 0) return Status::Error("cannot create a temporary file for the audio of " + video_path);
  close(fd);
  // 32-bit float PCM keeps whatever the stream holds; no -ar, so the rate stays native.
  const RunResult r = run({"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", video_path, "-map", "0:a:0", "-vn",
                           "-c:a", "pcm_f32le", "-f", "wav", temp});
  if (r.not_found || r.status != 0) {
    std::filesystem::remove(temp, ec);
    if (r.not_found) return Status::Error("ffmpeg is not installed (Debian: apt-get install ffmpeg); it extracts the audio of " + video_path);
    if (r.stderr_text.find("matches no streams") != std::string::npos)
      return Status::Error(video_path + ": the video has no audio stream");
    std::string reason = r.stderr_text;
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == '\r')) reason.pop_back();
    return Status::Error(video_path + ": ffmpeg could not extract its audio: " + reason);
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
