#include "protocol/connection.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "accelcal/error.hpp"
#include "protocol/binary_sample.hpp"
#include "protocol/codec.hpp"

namespace accelcal::protocol {

namespace {

constexpr std::size_t kMaxFdsPerMessage = 4;

// The first fd passed as SCM_RIGHTS in a received message; any others are closed.
std::optional<UniqueFd> first_received_fd(msghdr& header) {
  std::optional<UniqueFd> first;
  for (cmsghdr* c = CMSG_FIRSTHDR(&header); c != nullptr; c = CMSG_NXTHDR(&header, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_RIGHTS)
      continue;
    const std::size_t count = (c->cmsg_len - CMSG_LEN(0)) / sizeof(int);
    for (std::size_t i = 0; i < count; ++i) {
      int fd = -1;
      std::memcpy(&fd, CMSG_DATA(c) + i * sizeof(int), sizeof fd);
      UniqueFd received(fd);
      if (!first)
        first = std::move(received);  // the others close as `received` goes
    }
  }
  return first;
}

}  // namespace

Connection Connection::connect(const std::string& socket_path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof address.sun_path)
    throw Error(socket_path, "socket path too long");
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0)
    throw SystemError(socket_path, "cannot create socket", errno);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int err = errno;
    ::close(fd);
    throw SystemError(socket_path, "cannot connect to accelcald (is it running?)", err);
  }
  return Connection(fd, socket_path);
}

Connection Connection::adopt(UniqueFd socket, std::string name) {
  return Connection(socket.release(), std::move(name));
}

std::optional<UniqueFd> Connection::take_received_fd() {
  return std::exchange(received_fd_, std::nullopt);
}

Connection::Connection(Connection&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      buffer_(std::move(other.buffer_)),
      received_fd_(std::exchange(other.received_fd_, std::nullopt)) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0)
      ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    buffer_ = std::move(other.buffer_);
    received_fd_ = std::exchange(other.received_fd_, std::nullopt);
  }
  return *this;
}

Connection::~Connection() {
  if (fd_ >= 0)
    ::close(fd_);
}

void Connection::send(const Command& command) {
  send_line(format_command(command));
}

void Connection::send_line(std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::send(fd_, text.data(), text.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      throw SystemError(path_, "cannot send to accelcald", errno);
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

bool Connection::fill(std::chrono::steady_clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::max<long>(0, left.count())));
    if (ready < 0) {
      if (errno == EINTR)
        continue;
      throw SystemError(path_, "poll failed", errno);
    }
    if (ready == 0)
      return false;
    char chunk[16384];
    iovec data{chunk, sizeof chunk};
    // Room for a few fds: the daemon sends one (the sample ring); extra ones are closed.
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(int) * kMaxFdsPerMessage)> control{};
    msghdr header{};
    header.msg_iov = &data;
    header.msg_iovlen = 1;
    header.msg_control = control.data();
    header.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_, &header, MSG_CMSG_CLOEXEC);
    if (n >= 0) {
      if (auto fd = first_received_fd(header))
        received_fd_ = std::move(fd);
    }
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN)
        continue;
      throw SystemError(path_, "cannot read from accelcald", errno);
    }
    if (n == 0)
      throw Error(path_, "accelcald closed the connection");
    buffer_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }
}

std::optional<std::size_t> Connection::front_record_size() const {
  if (buffer_.empty() || buffer_[0] != kBinarySampleMagic[0])
    return 0;
  if (buffer_.size() < kBinarySampleMagic.size())
    return std::nullopt;
  const std::size_t size =
      binary_record_size(std::span<const char, 4>(buffer_.data(), kBinarySampleMagic.size()));
  if (size == 0)
    throw Error(path_, "corrupt binary sample record (its magic is neither ACS2 nor ACS1)");
  return size;
}

std::optional<std::string> Connection::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // A binary record in front of the buffer is skipped by read_line (read() decodes it).
    for (auto size = front_record_size(); size && *size > 0 && buffer_.size() >= *size;
         size = front_record_size())
      buffer_.erase(0, *size);
    if (front_record_size() == std::size_t{0}) {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        std::string line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return line;
      }
    }
    if (!fill(deadline))
      return std::nullopt;
  }
}

std::optional<Connection::RawItem> Connection::read_raw(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto size = front_record_size();
    if (size != std::size_t{0}) {
      if (size && buffer_.size() >= *size) {
        auto sample = from_binary(std::as_bytes(std::span(buffer_.data(), *size)));
        buffer_.erase(0, *size);
        if (sample)
          return RawItem{std::move(*sample)};
        throw Error(path_, "corrupt binary sample record");
      }
    } else {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        std::string line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return RawItem{std::move(line)};
      }
    }
    if (!fill(deadline))
      return std::nullopt;
  }
}

std::optional<Message> Connection::read(std::chrono::milliseconds timeout) {
  auto item = read_raw(timeout);
  if (!item)
    return std::nullopt;
  if (auto* sample = std::get_if<Sample>(&*item))
    return Message{std::move(*sample)};
  try {
    return decode(std::get<std::string>(*item));
  } catch (const Error& e) {
    throw Error(path_, std::string("malformed line from accelcald: ") + e.what());
  }
}

}  // namespace accelcal::protocol
