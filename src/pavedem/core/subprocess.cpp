#include "pavedem/core/subprocess.hpp"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "pavedem/core/files.hpp"

namespace pavedem {

int run_child(const std::vector<std::string>& args, std::string& log, const std::function<bool()>& interrupted) {
  int fd[2];
  if (::pipe(fd) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd[0]), ::close(fd[1]);
    return -1;
  }
  if (pid == 0) {
    ::dup2(fd[1], STDOUT_FILENO);
    ::dup2(fd[1], STDERR_FILENO);
    ::close(fd[0]), ::close(fd[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd[1]);
  char buf[512];
  bool stopped = false;
  for (;;) {
    if (interrupted && interrupted()) {
      ::kill(pid, SIGTERM);
      stopped = true;
      break;
    }
    // Wait at most 0.2 s at a time, so that a signal that came just before the wait is seen soon.
    pollfd p{fd[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, 200);
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd[0], buf, sizeof buf);
    if (n > 0)
      log.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR)
      break;  // the end of its output
  }
  ::close(fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (stopped) return kChildInterrupted;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string python_interpreter() {
  const char* env = std::getenv("PAVEDEM_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

ScriptRun run_python_script(const std::string& script, const std::string& path, const std::vector<std::string>& args,
                            const std::function<bool()>& interrupted) {
  write_atomic(path, script);
  ScriptRun r;
  r.python = python_interpreter();
  std::vector<std::string> argv = {r.python, path};
  argv.insert(argv.end(), args.begin(), args.end());
  r.status = run_child(argv, r.log, interrupted);
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return r;
}

}  // namespace pavedem
