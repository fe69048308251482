#include "avhmm/io/run_program.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

namespace avhmm::io {

ProgramRun run_program(const std::vector<std::string>& args, const std::function<void(const std::string&)>& on_line) {
  ProgramRun out;
  if (args.empty()) return out;
  int pipe_fd[2], exec_fd[2];
  if (pipe(pipe_fd) != 0) return out;
  // A close-on-exec pipe tells the parent whether execvp failed (and why).
  if (pipe2(exec_fd, O_CLOEXEC) != 0) {
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    return out;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    for (int fd : {pipe_fd[0], pipe_fd[1], exec_fd[0], exec_fd[1]}) close(fd);
    return out;
  }
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_RDWR);
    dup2(null_fd, 0);
    dup2(null_fd, 1);
    dup2(pipe_fd[1], 2);
    close(pipe_fd[0]);
    close(exec_fd[0]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    const int error = errno;
    (void)!write(exec_fd[1], &error, sizeof(error));
    _exit(127);
  }
  close(pipe_fd[1]);
  close(exec_fd[1]);
  int exec_error = 0;
  out.not_found = read(exec_fd[0], &exec_error, sizeof(exec_error)) == sizeof(exec_error);
  close(exec_fd[0]);
  char buffer[4096];
  ssize_t n;
  std::string pending;
  while ((n = read(pipe_fd[0], buffer, sizeof(buffer))) > 0) {
    out.stderr_text.append(buffer, n);
    if (!on_line) continue;
    pending.append(buffer, n);
    for (size_t end; (end = pending.find('\n')) != std::string::npos; pending.erase(0, end + 1))
      on_line(pending.substr(0, end));
  }
  if (on_line && !pending.empty()) on_line(pending);
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string last_line(const std::string& text) {
  size_t end = text.find_last_not_of("\r\n \t");
  if (end == std::string::npos) return "";
  const size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end + 1 - (start == std::string::npos ? 0 : start + 1));
}

}  // namespace avhmm::io
