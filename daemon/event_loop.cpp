#include "daemon/event_loop.hpp"

#include <array>
#include <cerrno>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::daemon {

namespace {
// epoll_event.data carries the fd in the low 32 bits and a generation in the high ones, so an
// event for an fd that was removed (and perhaps reused) within the same batch is recognised.
std::uint64_t pack(int fd, std::uint64_t generation) {
  return (generation << 32) | static_cast<std::uint32_t>(fd);
}
}  // namespace

EventLoop::EventLoop() : epoll_(::epoll_create1(EPOLL_CLOEXEC)) {
  if (!epoll_)
    throw SystemError("epoll", "cannot create the event loop", errno);
}

void EventLoop::add_fd(int fd, std::uint32_t events, Callback callback) {
  const std::uint64_t generation = next_generation_++ & 0xffffffffu;
  epoll_event ev{};
  ev.events = events;
  ev.data.u64 = pack(fd, generation);
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) != 0)
    throw SystemError("epoll fd " + std::to_string(fd), "cannot watch", errno);
  handlers_[fd] = Handler{generation, std::make_shared<Callback>(std::move(callback))};
}

void EventLoop::modify_fd(int fd, std::uint32_t events) {
  const auto it = handlers_.find(fd);
  if (it == handlers_.end())
    return;
  epoll_event ev{};
  ev.events = events;
  ev.data.u64 = pack(fd, it->second.generation);
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_MOD, fd, &ev) != 0)
    throw SystemError("epoll fd " + std::to_string(fd), "cannot change events", errno);
}

void EventLoop::remove_fd(int fd) {
  if (handlers_.erase(fd) != 0)
    ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, fd, nullptr);
}

void EventLoop::run_once(int timeout_ms) {
  std::array<epoll_event, 64> events{};
  const int n =
      ::epoll_wait(epoll_.get(), events.data(), static_cast<int>(events.size()), timeout_ms);
  if (n < 0) {
    if (errno == EINTR)
      return;
    throw SystemError("epoll", "wait failed", errno);
  }
  for (int i = 0; i < n; ++i) {
    const int fd = static_cast<int>(events[i].data.u64 & 0xffffffffu);
    const std::uint64_t generation = events[i].data.u64 >> 32;
    const auto it = handlers_.find(fd);
    if (it == handlers_.end() || it->second.generation != generation)
      continue;  // removed earlier in this batch
    // Keep the callback alive even if it removes itself.
    const std::shared_ptr<Callback> callback = it->second.callback;
    (*callback)(events[i].events);
  }
}

void EventLoop::run() {
  running_ = true;
  while (running_)
    run_once(-1);
}

}  // namespace accelcal::daemon
