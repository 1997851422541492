// The daemon's one event loop (epoll): every source of work (sensor timer, signals, the
// listening socket, clients, the solver's eventfd, GPIO lines) is a file descriptor with a
// callback. Other rooms add theirs with add_fd (e.g. the GPIO button's line request fd).
//
// One event is one callback. After each, the loop runs the end-of-event hooks (the server
// flushes every queued write in one batch and forgets the clients closed meanwhile): that is
// the only place where the end of an event happens, so nothing a handler calls (send,
// broadcast, a session hook) writes to a socket or frees a client under its caller's feet.
//
// A callback that throws does not stop the daemon: the loop logs it with the fd's source name,
// counts it (callback_failures) and calls the fd's failure handler, which closes what failed
// (a client, a session); the loop then goes on with the next event.
#pragma once

#include <sys/epoll.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "accelcal/unique_fd.hpp"

namespace accelcal::daemon {

class EventLoop {
 public:
  // Called with the epoll events that fired (EPOLLIN, EPOLLOUT, EPOLLHUP, ...).
  using Callback = std::function<void(std::uint32_t events)>;
  // Called, on the loop, after the fd's callback threw (with what it threw, in words).
  using FailureHandler = std::function<void(const std::string& what)>;
  using Hook = std::function<void()>;
  using HookId = std::uint64_t;

  EventLoop();  // throws accelcal::SystemError
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  // Watches `fd` (not owned: the caller keeps it open until remove_fd). `source` names it in
  // logs ("client 3", "sensor timer"). Throws accelcal::SystemError, e.g. for an fd already
  // watched. Safe to call from a callback.
  void add_fd(int fd, std::uint32_t events, Callback callback, std::string source = {},
              FailureHandler on_failure = {});
  // Changes the events watched (e.g. adds EPOLLOUT while a client's queue is not empty).
  void modify_fd(int fd, std::uint32_t events);
  // Stops watching; pending events of this fd in the current batch are not delivered.
  // Safe to call from any callback, including the fd's own.
  void remove_fd(int fd);
  bool watches(int fd) const { return handlers_.count(fd) != 0; }

  // Runs `hook` after every event, in the order added. Not to be added or removed from a hook.
  HookId add_end_of_event(Hook hook);
  void remove_end_of_event(HookId id);

  // Dispatches until stop(). Only epoll itself failing ends it with an exception.
  void run();
  // Dispatches one batch, waiting at most timeout_ms (-1: forever). For tests.
  void run_once(int timeout_ms);
  void stop() { running_ = false; }

  // Callbacks (or end-of-event hooks) that threw since the start.
  std::uint64_t callback_failures() const { return callback_failures_; }

 private:
  struct Watched {
    Callback callback;
    std::string source;
    FailureHandler on_failure;
  };
  struct Handler {
    std::uint64_t generation = 0;
    std::shared_ptr<const Watched> watched;  // shared: a callback may remove its own fd
  };
  void dispatch(const Watched& watched, std::uint32_t events);
  void end_event();
  void failed(const std::string& source, const std::string& what, const FailureHandler& handler);

  UniqueFd epoll_;
  std::unordered_map<int, Handler> handlers_;
  std::uint64_t next_generation_ = 1;
  std::vector<std::pair<HookId, Hook>> end_hooks_;
  HookId next_hook_ = 1;
  std::uint64_t callback_failures_ = 0;
  bool running_ = false;
};

}  // namespace accelcal::daemon
