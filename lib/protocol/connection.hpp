// A client's connection to accelcald: connect, send commands, read messages with a timeout.
// Small on purpose: accelctl, the tests and third-party C++ clients use it.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "accelcal/unique_fd.hpp"
#include "protocol/command.hpp"
#include "protocol/messages.hpp"

namespace accelcal::protocol {

class Connection {
 public:
  // Connects to the daemon's Unix socket. Throws accelcal::SystemError naming the path.
  static Connection connect(const std::string& socket_path);
  // Takes a connected stream socket (a socketpair end in tests, an inherited fd); `name` is
  // used in error messages in place of the path.
  static Connection adopt(UniqueFd socket, std::string name);

  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  void send(const Command& command);
  void send_line(std::string_view text);  // sent as is; add the '\n' yourself

  // The next JSON line, waiting at most `timeout`; nullopt on timeout. Throws accelcal::Error
  // when the daemon closed the connection. Binary sample records are decoded into SAMPLE
  // lines' equivalents by read().
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);

  // The next message (JSON or binary record), waiting at most `timeout`; nullopt on timeout.
  std::optional<Message> read(std::chrono::milliseconds timeout);

  // The next item as it came, for a relay that forwards lines verbatim and wants samples
  // without a JSON parse: a binary record decoded, or a JSON line undecoded. Binary records
  // carry no wall clock (time_unix_s is 0).
  using RawItem = std::variant<Sample, std::string>;
  std::optional<RawItem> read_raw(std::chrono::milliseconds timeout);

  // Reads until a message of type T arrives (others are discarded) or the deadline passes.
  template <typename T>
  std::optional<T> read_until(std::chrono::milliseconds timeout);

  // The file descriptor that came as SCM_RIGHTS with the bytes read so far (the SAMPLE_RING
  // line carries the ring's memfd), once; nullopt if none is pending. Only one is kept: a
  // later one replaces an untaken one, and more than one in a message are closed.
  std::optional<UniqueFd> take_received_fd();

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

 private:
  Connection(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  // Reads more bytes into buffer_; false on timeout.
  bool fill(std::chrono::steady_clock::time_point deadline);
  // Bytes of the binary record at the front of buffer_ (ACS2 or ACS1, by its magic): 0 if the
  // front is a JSON line, nullopt while too few bytes have come to tell. Throws accelcal::Error
  // on a magic that no record has.
  std::optional<std::size_t> front_record_size() const;

  int fd_ = -1;
  std::string path_;
  std::string buffer_;
  std::optional<UniqueFd> received_fd_;
};

template <typename T>
std::optional<T> Connection::read_until(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      return std::nullopt;
    auto message = read(left);
    if (!message)
      return std::nullopt;
    if (auto* wanted = std::get_if<T>(&*message))
      return std::move(*wanted);
  }
}

}  // namespace accelcal::protocol
