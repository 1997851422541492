// Sends to many non-blocking sockets with as few system calls as possible. Publishing one
// sample to 64 clients is 64 socket writes; in a VM a system call's entry and exit cost more
// than the Unix-socket write itself, so with io_uring the whole batch goes to the kernel in one
// io_uring_enter and the kernel does each send inline (every one is MSG_DONTWAIT, so none ever
// waits). Where io_uring is missing (built without liburing, an old kernel, a seccomp filter,
// kernel.io_uring_disabled) it falls back to one sendmsg per write: same results, more calls.
#pragma once

#include <sys/types.h>
#include <sys/uio.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace accelcal::daemon {

struct SocketWrite {
  int fd = -1;
  std::span<const iovec> iov;  // must stay valid until send_all() returns
  ssize_t result = 0;          // bytes written, or -errno (-EAGAIN: the socket is full)
};

class SocketBatchSender {
 public:
  // `use_io_uring` false (the [socket] io_uring key) never tries it. Never throws: a ring that
  // cannot be set up, or a kernel that would wait on a full socket despite MSG_DONTWAIT
  // (checked once here), means the sendmsg fallback; fallback_reason() says why.
  explicit SocketBatchSender(bool use_io_uring);
  ~SocketBatchSender();
  SocketBatchSender(const SocketBatchSender&) = delete;
  SocketBatchSender& operator=(const SocketBatchSender&) = delete;

  // Writes each entry (MSG_NOSIGNAL | MSG_DONTWAIT) and fills in its result. Order between
  // different fds is unspecified; entries must not share an fd.
  void send_all(std::span<SocketWrite> writes);

  bool uses_io_uring() const { return ring_ != nullptr; }
  const char* mechanism() const { return ring_ ? "io_uring" : "sendmsg"; }
  const std::string& fallback_reason() const { return fallback_reason_; }
  std::uint64_t system_calls() const { return system_calls_; }

 private:
  struct Ring;
  void send_one_by_one(std::span<SocketWrite> writes);

  std::unique_ptr<Ring> ring_;
  std::string fallback_reason_;
  std::uint64_t system_calls_ = 0;
};

}  // namespace accelcal::daemon
