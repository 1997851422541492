// A real Mosquitto broker (Debian's /usr/sbin/mosquitto) for a test: on 127.0.0.1 and a free
// port, optionally with TLS (certificates made with openssl at test time) and a password
// file; persistence on, so a subscriber's session survives a kill and restart.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "common/files.hpp"
#include "common/run_program.hpp"

namespace accelcal::test {

inline constexpr const char* kMosquittoPath = "/usr/sbin/mosquitto";

// A TCP port on 127.0.0.1 that nothing listens on right now.
inline int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    ::close(fd);
    throw std::runtime_error("no free port");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

inline bool port_accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

struct BrokerOptions {
  bool tls = false;
  std::string username;  // non-empty: a password file with this user, anonymous refused
  std::string password;
};

inline BrokerOptions with_password(std::string username, std::string password, bool tls = false) {
  BrokerOptions o;
  o.tls = tls;
  o.username = std::move(username);
  o.password = std::move(password);
  return o;
}

inline RunOptions time_limit(std::chrono::milliseconds timeout) {
  RunOptions o;
  o.timeout = timeout;
  return o;
}

// Output merged, a time limit.
inline RunOptions merged_output(std::chrono::milliseconds timeout) {
  RunOptions o;
  o.merge_stderr = true;
  o.timeout = timeout;
  return o;
}

// Test certificates: a CA and a server certificate for 127.0.0.1 signed by it.
inline void make_test_certificates(const std::filesystem::path& dir) {
  auto run = [](std::vector<std::string> argv) {
    auto r = run_program(argv, merged_output(std::chrono::seconds(60)));
    if (r.exit_code != 0)
      throw std::runtime_error("openssl failed: " + r.out);
  };
  const std::string d = dir.string();
  run({"/usr/bin/openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj",
       "/CN=accelcal test CA", "-keyout", d + "/ca.key", "-out", d + "/ca.crt"});
  run({"/usr/bin/openssl", "req", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=127.0.0.1",
       "-keyout", d + "/server.key", "-out", d + "/server.csr"});
  spit(dir / "san.ext", "subjectAltName=IP:127.0.0.1,DNS:localhost\n");
  run({"/usr/bin/openssl", "x509", "-req", "-in", d + "/server.csr", "-CA", d + "/ca.crt", "-CAkey",
       d + "/ca.key", "-CAcreateserial", "-days", "2", "-extfile", d + "/san.ext", "-out",
       d + "/server.crt"});
}

class MosquittoBroker {
 public:
  // port 0: a free one.
  MosquittoBroker(const std::filesystem::path& dir, BrokerOptions options = {}, int port = 0)
      : dir_(dir), options_(std::move(options)), port_(port != 0 ? port : free_loopback_port()) {
    std::filesystem::create_directories(dir_ / "persist");
    std::string conf = fmt::format(
        "user root\nlistener {} 127.0.0.1\npersistence true\npersistence_location {}/\n"
        "autosave_interval 1\nmax_queued_messages 100000\nlog_dest stderr\n"
        "log_type error\nlog_type warning\nlog_type notice\n",
        port_, (dir_ / "persist").string());
    if (options_.username.empty()) {
      conf += "allow_anonymous true\n";
    } else {
      const std::string pwfile = (dir_ / "passwords").string();
      auto r = run_program(
          {"/usr/bin/mosquitto_passwd", "-b", "-c", pwfile, options_.username, options_.password},
          merged_output(std::chrono::seconds(30)));
      if (r.exit_code != 0)
        throw std::runtime_error("mosquitto_passwd failed: " + r.out);
      conf += "allow_anonymous false\npassword_file " + pwfile + "\n";
    }
    if (options_.tls) {
      make_test_certificates(dir_);
      conf += fmt::format("cafile {0}/ca.crt\ncertfile {0}/server.crt\nkeyfile {0}/server.key\n",
                          dir_.string());
    }
    spit(dir_ / "mosquitto.conf", conf);
    start();
  }

  void start() {
    process_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{kMosquittoPath, "-c", (dir_ / "mosquitto.conf").string()},
        dir_ / "mosquitto.log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!port_accepts(port_)) {
      if (std::chrono::steady_clock::now() > deadline || !process_->running())
        throw std::runtime_error("mosquitto did not start: " + process_->log());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  void kill() { process_->kill_now(); }
  void stop() { process_->stop(); }

  int port() const { return port_; }
  std::filesystem::path ca_file() const { return dir_ / "ca.crt"; }
  std::string log() const { return process_ ? process_->log() : ""; }

 private:
  std::filesystem::path dir_;
  BrokerOptions options_;
  int port_;
  std::unique_ptr<ChildProcess> process_;
};

}  // namespace accelcal::test
