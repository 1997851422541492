#include "daemon/socket_batch.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

#include "accelcal/unique_fd.hpp"

#if ACCELCALD_HAVE_IO_URING
#include <liburing.h>
#endif

namespace accelcal::daemon {

namespace {
constexpr int kSendFlags = MSG_NOSIGNAL | MSG_DONTWAIT;
}  // namespace

#if ACCELCALD_HAVE_IO_URING

struct SocketBatchSender::Ring {
  static constexpr unsigned kEntries = 256;
  io_uring ring{};
  bool ready = false;  // io_uring_queue_init succeeded
  std::array<msghdr, kEntries> headers{};

  Ring() = default;
  Ring(const Ring&) = delete;
  Ring& operator=(const Ring&) = delete;
  ~Ring() {
    if (ready)
      io_uring_queue_exit(&ring);
  }
};

namespace {

std::string errno_text(int error) {
  return std::strerror(error);
}

// Fills a socket pair's send side, then checks that an io_uring send with MSG_DONTWAIT reports
// -EAGAIN at once instead of waiting for room: the batch path relies on every send completing
// inside io_uring_enter. Returns "" when it does, else what went wrong.
std::string probe_nonblocking_send(io_uring& ring) {
  std::array<int, 2> pair{};
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, pair.data()) != 0)
    return "socketpair: " + errno_text(errno);
  UniqueFd sender(pair[0]), receiver(pair[1]);
  const int small = 4096;
  ::setsockopt(sender.get(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small);
  static const std::array<char, 4096> filler{};
  while (::send(sender.get(), filler.data(), filler.size(), kSendFlags) > 0) {
  }
  io_uring_sqe* sqe = io_uring_get_sqe(&ring);
  io_uring_prep_send(sqe, sender.get(), filler.data(), 1, kSendFlags);
  const int submitted = io_uring_submit(&ring);
  if (submitted != 1)
    return "io_uring_submit: " + errno_text(-submitted);
  io_uring_cqe* cqe = nullptr;
  if (io_uring_peek_cqe(&ring, &cqe) == 0) {
    const int result = cqe->res;
    io_uring_cqe_seen(&ring, cqe);
    return result == -EAGAIN ? std::string()
                             : "probe send on a full socket returned " + std::to_string(result);
  }
  // The kernel queued the send to wait for room: unusable here. Closing the receiver makes
  // the pending send fail, so it no longer refers to `filler` when the ring goes.
  receiver.reset();
  __kernel_timespec wait{.tv_sec = 1, .tv_nsec = 0};
  if (io_uring_wait_cqe_timeout(&ring, &cqe, &wait) == 0)
    io_uring_cqe_seen(&ring, cqe);
  return "this kernel waits on a full socket despite MSG_DONTWAIT";
}

}  // namespace

SocketBatchSender::SocketBatchSender(bool use_io_uring) {
  if (!use_io_uring) {
    fallback_reason_ = "disabled by [socket] io_uring = false";
    return;
  }
  auto ring = std::make_unique<Ring>();
  if (const int rc = io_uring_queue_init(Ring::kEntries, &ring->ring, 0); rc < 0) {
    fallback_reason_ = "io_uring_setup: " + errno_text(-rc);
    return;
  }
  ring->ready = true;
  fallback_reason_ = probe_nonblocking_send(ring->ring);
  if (fallback_reason_.empty())
    ring_ = std::move(ring);
}

SocketBatchSender::~SocketBatchSender() = default;

void SocketBatchSender::send_all(std::span<SocketWrite> writes) {
  if (!ring_) {
    send_one_by_one(writes);
    return;
  }
  io_uring& ring = ring_->ring;
  while (!writes.empty()) {
    const std::size_t count = std::min<std::size_t>(writes.size(), Ring::kEntries);
    for (std::size_t i = 0; i < count; ++i) {
      io_uring_sqe* sqe = io_uring_get_sqe(&ring);
      if (writes[i].iov.size() == 1) {
        // The usual case (one sample): a plain send spares the kernel copying a msghdr.
        io_uring_prep_send(sqe, writes[i].fd, writes[i].iov[0].iov_base, writes[i].iov[0].iov_len,
                           kSendFlags);
      } else {
        msghdr& header = ring_->headers[i];
        header = msghdr{};
        header.msg_iov = const_cast<iovec*>(writes[i].iov.data());
        header.msg_iovlen = writes[i].iov.size();
        io_uring_prep_sendmsg(sqe, writes[i].fd, &header, kSendFlags);
      }
      io_uring_sqe_set_data64(sqe, i);
      writes[i].result = -EINPROGRESS;
    }
    // Each send runs inside this one call (MSG_DONTWAIT: the probe showed none is deferred),
    // so the completions are already in the ring when it returns; the loop below only
    // guards against a kernel that differs, and then waits rather than reuse the headers.
    int submitted = 0;
    do {
      submitted = io_uring_submit(&ring);
    } while (submitted == -EINTR);
    ++system_calls_;
    if (submitted < 0) {
      // Nothing reached the kernel; prepared entries must not go out later with stale
      // buffers, so the ring goes (its queue with it) and this and later batches use sendmsg.
      fallback_reason_ = "io_uring_submit: " + errno_text(-submitted);
      ring_.reset();
      send_one_by_one(writes);
      return;
    }
    std::size_t done = 0;
    while (done < static_cast<std::size_t>(submitted)) {
      io_uring_cqe* cqe = nullptr;
      int rc = io_uring_peek_cqe(&ring, &cqe);
      if (rc != 0) {
        ++system_calls_;
        rc = io_uring_wait_cqe(&ring, &cqe);
        if (rc == -EINTR)
          continue;
        if (rc != 0)
          break;
      }
      writes[io_uring_cqe_get_data64(cqe)].result = cqe->res;
      io_uring_cqe_seen(&ring, cqe);
      ++done;
    }
    writes = writes.subspan(count);
  }
}

#else  // built without liburing

struct SocketBatchSender::Ring {};

SocketBatchSender::SocketBatchSender(bool use_io_uring) {
  fallback_reason_ =
      use_io_uring ? "built without liburing" : "disabled by [socket] io_uring = false";
}

SocketBatchSender::~SocketBatchSender() = default;

void SocketBatchSender::send_all(std::span<SocketWrite> writes) {
  send_one_by_one(writes);
}

#endif

void SocketBatchSender::send_one_by_one(std::span<SocketWrite> writes) {
  for (SocketWrite& write : writes) {
    msghdr header{};
    header.msg_iov = const_cast<iovec*>(write.iov.data());
    header.msg_iovlen = write.iov.size();
    ssize_t n = 0;
    do {
      ++system_calls_;
      n = ::sendmsg(write.fd, &header, kSendFlags);
    } while (n < 0 && errno == EINTR);
    write.result = n < 0 ? -errno : n;
  }
}

}  // namespace accelcal::daemon
