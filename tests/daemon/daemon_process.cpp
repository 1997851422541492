#include "daemon_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "accelcal/error.hpp"

namespace accelcal::test {

std::string fast_sim_config(const std::filesystem::path& dir, const std::string& extra) {
  return fmt::format(R"([sensor]
kind = "sim"
rate_hz = 100
[sim]
seed = 7
time_scale = 20
[calibration]
state_directory = "{0}/state"
start_when_uncalibrated = false
target_error_mg = 0
[socket]
path = "{0}/accelcald.sock"
[logging]
level = "debug"
{1}
)",
                     dir.string(), extra);
}

DaemonProcess::DaemonProcess(const std::filesystem::path& dir, const std::string& config_text)
    : dir_(dir),
      config_(dir / "accelcald.toml"),
      socket_(dir / "accelcald.sock"),
      state_(dir / "state"),
      log_(dir / "accelcald.log") {
  std::ofstream(config_) << config_text;
  pid_ = ::fork();
  if (pid_ < 0)
    throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    ::execl(ACCELCALD_PATH, ACCELCALD_PATH, "--config", config_.c_str(), nullptr);
    ::_exit(127);
  }
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    if (!wait_exit(5s)) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
}

bool DaemonProcess::wait_ready(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    try {
      auto c = protocol::Connection::connect(socket_.string());
      return true;
    } catch (const Error&) {
      std::this_thread::sleep_for(20ms);
    }
  }
  return false;
}

protocol::Connection DaemonProcess::connect() {
  auto c = protocol::Connection::connect(socket_.string());
  if (!c.read_until<protocol::Version>(5s))
    throw std::runtime_error("no VERSION from accelcald");
  return c;
}

void DaemonProcess::signal(int signo) {
  if (pid_ > 0)
    ::kill(pid_, signo);
}

std::optional<int> DaemonProcess::wait_exit(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (pid_ > 0 && std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(10ms);
  }
  return std::nullopt;
}

std::string DaemonProcess::log() const {
  std::ifstream in(log_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace accelcal::test
