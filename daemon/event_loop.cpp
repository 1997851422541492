#include "daemon/event_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <exception>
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

void EventLoop::add_fd(int fd, std::uint32_t events, Callback callback, std::string source,
                       FailureHandler on_failure) {
  const std::uint64_t generation = next_generation_++ & 0xffffffffu;
  epoll_event ev{};
  ev.events = events;
  ev.data.u64 = pack(fd, generation);
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) != 0)
    throw SystemError("epoll fd " + std::to_string(fd), "cannot watch", errno);
  if (source.empty())
    source = "fd " + std::to_string(fd);
  handlers_[fd] =
      Handler{generation, std::make_shared<const Watched>(Watched{
                              std::move(callback), std::move(source), std::move(on_failure)})};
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

EventLoop::HookId EventLoop::add_end_of_event(Hook hook) {
  end_hooks_.emplace_back(next_hook_, std::move(hook));
  return next_hook_++;
}

void EventLoop::remove_end_of_event(HookId id) {
  std::erase_if(end_hooks_, [id](const auto& entry) { return entry.first == id; });
}

void EventLoop::failed(const std::string& source, const std::string& what,
                       const FailureHandler& handler) {
  ++callback_failures_;
  spdlog::error("internal error in {}: {}; closing it, the daemon goes on", source, what);
  if (!handler)
    return;
  try {
    handler(what);
  } catch (const std::exception& e) {
    ++callback_failures_;
    spdlog::error("internal error closing {}: {}", source, e.what());
  }
}

void EventLoop::dispatch(const Watched& watched, std::uint32_t events) {
  try {
    watched.callback(events);
  } catch (const std::exception& e) {
    failed(watched.source, e.what(), watched.on_failure);
  } catch (...) {
    failed(watched.source, "unknown exception", watched.on_failure);
  }
}

void EventLoop::end_event() {
  for (const auto& [id, hook] : end_hooks_) {
    try {
      hook();
    } catch (const std::exception& e) {
      failed("end of event", e.what(), {});
    }
  }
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
    // Kept alive here even if the callback removes its own fd.
    const std::shared_ptr<const Watched> watched = it->second.watched;
    dispatch(*watched, events[i].events);
    end_event();
  }
}

void EventLoop::run() {
  running_ = true;
  while (running_)
    run_once(-1);
}

}  // namespace accelcal::daemon
