// The daemon's one event loop (epoll): every source of work (sensor timer, signals, the
// listening socket, clients, the solver's eventfd, GPIO lines) is a file descriptor with a
// callback. Other rooms add theirs with add_fd (e.g. the GPIO button's line request fd).
#pragma once

#include <sys/epoll.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>

#include "accelcal/unique_fd.hpp"

namespace accelcal::daemon {

class EventLoop {
 public:
  // Called with the epoll events that fired (EPOLLIN, EPOLLOUT, EPOLLHUP, ...).
  using Callback = std::function<void(std::uint32_t events)>;

  EventLoop();  // throws accelcal::SystemError
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  // Watches `fd` (not owned: the caller keeps it open until remove_fd). Throws
  // accelcal::SystemError, e.g. for an fd already watched. Safe to call from a callback.
  void add_fd(int fd, std::uint32_t events, Callback callback);
  // Changes the events watched (e.g. adds EPOLLOUT while a client's queue is not empty).
  void modify_fd(int fd, std::uint32_t events);
  // Stops watching; pending events of this fd in the current batch are not delivered.
  // Safe to call from any callback, including the fd's own.
  void remove_fd(int fd);
  bool watches(int fd) const { return handlers_.count(fd) != 0; }

  // Dispatches until stop(). Exceptions from callbacks propagate out of run().
  void run();
  // Dispatches one batch, waiting at most timeout_ms (-1: forever). For tests.
  void run_once(int timeout_ms);
  void stop() { running_ = false; }

 private:
  struct Handler {
    std::uint64_t generation = 0;
    std::shared_ptr<Callback> callback;
  };
  UniqueFd epoll_;
  std::unordered_map<int, Handler> handlers_;
  std::uint64_t next_generation_ = 1;
  bool running_ = false;
};

}  // namespace accelcal::daemon
