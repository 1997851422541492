// Runs a program (no shell) with its output captured and a time limit: for tests of the real
// binaries. The child's stdin is a file or /dev/null; stdout and stderr are read as they come,
// so a chatty program never blocks on a full pipe.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "accelcal/unique_fd.hpp"

namespace accelcal::test {

struct ProgramRun {
  int exit_code = -1;  // the exit status, 128 + the signal, or -1 when killed at the timeout
  std::string out;     // stdout (with merge_stderr: stdout and stderr as they came)
  std::string err;     // stderr (empty with merge_stderr)
};

struct RunOptions {
  std::filesystem::path stdin_file;  // empty: /dev/null
  bool merge_stderr = false;
  std::chrono::milliseconds timeout = std::chrono::minutes(5);
};

inline ProgramRun run_program(const std::vector<std::string>& argv,
                              const RunOptions& options = {}) {
  if (argv.empty())
    throw std::invalid_argument("run_program: no program");
  std::array<UniqueFd, 2> read_ends;  // stdout, stderr (unused with merge_stderr)
  std::array<int, 2> write_ends{-1, -1};
  const std::size_t pipes = options.merge_stderr ? 1 : 2;
  for (std::size_t i = 0; i < pipes; ++i) {
    std::array<int, 2> fds{};
    if (::pipe2(fds.data(), O_CLOEXEC) != 0)
      throw std::runtime_error("run_program: pipe failed");
    read_ends[i].reset(fds[0]);
    write_ends[i] = fds[1];
  }
  const std::string input = options.stdin_file.empty() ? "/dev/null" : options.stdin_file.string();
  std::vector<char*> args;  // built before fork: the child only calls async-signal-safe functions
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0)
    throw std::runtime_error("run_program: fork failed");
  if (pid == 0) {
    const int in = ::open(input.c_str(), O_RDONLY);
    if (in < 0 || ::dup2(in, STDIN_FILENO) < 0 || ::dup2(write_ends[0], STDOUT_FILENO) < 0 ||
        ::dup2(write_ends[pipes - 1], STDERR_FILENO) < 0)
      ::_exit(127);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  for (std::size_t i = 0; i < pipes; ++i)
    ::close(write_ends[i]);

  ProgramRun run;
  std::array<std::string*, 2> sinks{&run.out, &run.err};
  const auto deadline = std::chrono::steady_clock::now() + options.timeout;
  std::size_t open = pipes;
  bool timed_out = false;
  // Read until every pipe is at its end (the child, and anything it started, closed them).
  while (open > 0) {
    std::array<pollfd, 2> polled{};
    for (std::size_t i = 0; i < pipes; ++i)
      polled[i] = {read_ends[i] ? read_ends[i].get() : -1, POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    if (::poll(polled.data(), pipes, static_cast<int>(std::min<long>(left.count(), 100))) < 0)
      continue;  // EINTR
    for (std::size_t i = 0; i < pipes; ++i) {
      if (polled[i].revents == 0)
        continue;
      char buffer[4096];
      const ssize_t n = ::read(read_ends[i].get(), buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        read_ends[i].reset();
        --open;
      }
    }
  }
  if (timed_out)
    ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!timed_out)
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

}  // namespace accelcal::test
