// A program started in the background for a test (the bridge, the broker), its output in a
// file; stopped (SIGTERM, then SIGKILL) when the object goes. Every wait is bounded.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/files.hpp"

namespace accelcal::test {

class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> argv, std::filesystem::path log)
      : argv_(std::move(argv)), log_(std::move(log)) {
    start();
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { stop(); }

  void start() {
    pid_ = ::fork();
    if (pid_ < 0)
      throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      std::vector<char*> args;
      for (auto& a : argv_)
        args.push_back(a.data());
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }

  void signal(int signo) const {
    if (pid_ > 0)
      ::kill(pid_, signo);
  }

  // The exit status (128 + signal when killed), or nullopt if still running at the timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline)
        return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_;
  }

  bool running() {
    if (pid_ <= 0)
      return false;
    return !wait_exit(std::chrono::milliseconds(0)).has_value();
  }

  void stop() {
    if (pid_ <= 0)
      return;
    signal(SIGTERM);
    if (!wait_exit(std::chrono::seconds(5))) {
      signal(SIGKILL);
      wait_exit(std::chrono::seconds(5));
    }
  }

  void kill_now() {
    signal(SIGKILL);
    wait_exit(std::chrono::seconds(5));
  }

  pid_t pid() const { return pid_; }
  std::string log() const { return slurp(log_); }

 private:
  std::vector<std::string> argv_;
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> exit_;
};

}  // namespace accelcal::test
