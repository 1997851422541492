// The socket server: listens on the Unix socket (or an inherited fd from systemd), accepts
// clients, parses their commands and sends them messages through bounded queues. It only
// encodes and sends: what a command does is the daemon's business (CommandHandler).
//
// Each client has its own queue. Samples are encoded once per sample for all watchers and
// shared; a client whose queue is full loses samples (counted, and told with an OVERFLOW
// object once it reads again) and is disconnected after `drop_limit` losses in a row. Nothing a
// client does can block the loop or delay another client.
//
// Writes are batched per event: send, broadcast and publish_sample only queue; everything queued
// while the loop handles one event (a FIFO batch of samples for all watchers, broadcasts, a
// command's answers) goes out at the end of that event (EventLoop::add_end_of_event) in one
// SocketBatchSender call, i.e. one io_uring_enter for all clients instead of one sendmsg each.
// A client whose socket is full waits for EPOLLOUT and is flushed from there. A client closed
// during an event (by a failed write, a full queue, EOF) is forgotten only at its end, so no
// handler ever holds a reference to a freed client.
//
// When accept() fails for want of resources (the process is out of fds: EMFILE, ENFILE, ...),
// the pending connection stays in the listen backlog and the listening socket stays readable,
// so a level-triggered loop would call accept() again at once, for ever. Instead the listening
// socket is taken out of the loop for a while (50 ms, doubling up to 2 s while it goes on) and
// tried again from a timer; the episode is logged when it starts, at most once a minute while it
// lasts, and when it ends, and counted in ServerStats. Connected clients are served throughout.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "accelcal/unique_fd.hpp"
#include "daemon/config.hpp"
#include "daemon/event_loop.hpp"
#include "daemon/loop_sources.hpp"
#include "daemon/peer_access.hpp"
#include "daemon/socket_batch.hpp"
#include "protocol/command.hpp"
#include "protocol/messages.hpp"
#include "protocol/sample_ring.hpp"

namespace accelcal::daemon {

using ClientId = std::uint64_t;

struct ServerStats {
  std::uint64_t accepted = 0;
  std::uint64_t refused_full = 0;       // connections refused: too many clients
  std::uint64_t dropped_samples = 0;    // over all clients
  std::uint64_t disconnected_slow = 0;  // clients dropped for not reading
  std::uint64_t bad_commands = 0;
  // accept() calls that failed for want of resources (EMFILE, ENFILE, ENOBUFS, ENOMEM); each
  // paused the listening socket (see Server::accept_failed).
  std::uint64_t accept_failures = 0;
};

class Server {
 public:
  // Called for every well-formed command except WATCH (handled here) and control commands
  // from peers that may not send them (refused here).
  using CommandHandler = std::function<void(ClientId, const protocol::Command&)>;
  using ConnectHandler = std::function<void(ClientId)>;

  // Binds config.path (replacing a stale socket file, refusing if another daemon answers on
  // it), or uses `inherited_fd` (already listening, e.g. from sd_listen_fds). Throws
  // accelcal::Error / SystemError naming the path.
  Server(EventLoop& loop, const SocketConfig& config, std::string release,
         CommandHandler on_command, std::optional<int> inherited_fd = std::nullopt);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Called once per sample: encodes it (once per variant) and queues it to every watcher.
  // send, broadcast and publish_sample queue only: the loop's end of event writes.
  // `sample.raw_g` must be set; it is sent only to clients that asked for raw.
  void publish_sample(const protocol::Sample& sample);
  // Queues to every watching client (STATUS, CAL_PROGRESS, CAL_RESULT, ...).
  void broadcast(const protocol::Message& message);
  void send(ClientId client, const protocol::Message& message);

  // Applies a new configuration's limits and `group` (SIGHUP): the socket file is given to the
  // new group, and every control command from then on, from connected clients too, is checked
  // against it. The socket's path is kept. Throws accelcal::Error for an unknown group (then
  // nothing is changed).
  void update_limits(const SocketConfig& config);
  bool may_control(const PeerCredentials& peer) const { return policy_.allows_control(peer); }

  int client_count() const;
  int watcher_count() const;
  const ServerStats& stats() const { return stats_; }
  // Every ServerStats counter and the write system calls, by name (STATUS "server").
  std::vector<std::pair<std::string, std::uint64_t>> named_counters() const;
  const SocketBatchSender& sender() const { return sender_; }
  void set_on_connect(ConnectHandler handler) { on_connect_ = std::move(handler); }

 private:
  struct Chunk {
    std::shared_ptr<const std::string> bytes;
    bool is_sample = false;
    int passes_fd = -1;  // sent alone, with this fd as SCM_RIGHTS (SAMPLE_RING's memfd)
  };
  struct Client {
    ClientId id = 0;
    UniqueFd fd;
    PeerCredentials peer;
    bool peer_known = false;  // SO_PEERCRED answered (else the peer may not control)
    protocol::Watch watch;
    std::string input;
    bool discarding = false;  // inside an oversized line: skip to its newline
    std::deque<Chunk> queue;
    std::size_t offset = 0;  // bytes of queue.front() already written
    std::size_t queued_samples = 0;
    std::uint64_t batch_event = 0;  // event_serial_ of the samples counted in batch_samples
    std::size_t batch_samples = 0;  // samples queued during that event
    bool writable_wanted = false;   // socket full: waiting for EPOLLOUT
    bool pending = false;           // in pending_: has data for the end-of-event flush
    std::uint64_t dropped_since_notice = 0;
    std::uint64_t dropped_in_a_row = 0;
    std::uint64_t dropped_total = 0;
    // Reads nothing more and is sent nothing new: closed once its queue is written (or after
    // kCloseLinger), so the replies to what it sent before an EOF, or the notice of why it is
    // being dropped, reach it.
    bool closing = false;
    const char* closing_why = "";
    std::chrono::steady_clock::time_point close_by;
    bool dead = false;  // closed; erased by reap() at the end of the event
  };

  void accept_clients();
  // accept() failed with `error` (not EAGAIN): pause the listening socket and log the episode.
  void accept_failed(int error);
  void resume_accepting();  // the pause's timer fired
  void on_client_event(ClientId id, std::uint32_t events);
  // Returns false if the client was closed.
  bool read_from(Client& client);
  void handle_line(Client& client, std::string_view line);
  void enqueue(Client& client, Chunk chunk);
  // Writes what the socket takes (EPOLLOUT path); false if the client was closed.
  bool flush(Client& client);
  // Writes every pending client's queue in one batch (repeated while sockets take it all).
  void flush_pending();
  // Up to kMaxIov chunks of the client's queue, from its write offset.
  std::span<const iovec> gather(Client& client, std::vector<iovec>& storage);
  // Pops what a write took (nothing for -EAGAIN); false if the write failed and closed it.
  bool account_write(Client& client, ssize_t result);
  void want_writable(Client& client, bool want);  // EPOLLOUT on or off
  // The end of an event (run by the loop after every event): flush, then erase closed clients.
  void finish_event();
  // Closes the socket at once; the Client is erased by reap() at the end of the event.
  void close_client(ClientId id, const char* why);
  // Stops reading the client and sending it anything new; closes it once its queue is written.
  void close_after_flush(Client& client, const char* why);
  // Closes the closing clients whose queue is written (end of event) or whose time is up.
  void close_flushed();
  void close_lingering();  // linger_timer_ fired
  // drop_limit reached: its unsent samples are dropped, it is told what it lost, then closed.
  void drop_slow_client(Client& client);
  void reap();
  void send_now(Client& client, const protocol::Message& message);
  // ?WATCH={"shm":true} or {"shm":2}: the ring of that version (each made on first use),
  // offered with its memfd.
  void offer_ring(Client& client);
  // The client no longer reads its ring (closed, or a new WATCH).
  void leave_ring(const Client& client);
  // Sends the front chunk that carries an fd (one sendmsg with SCM_RIGHTS); false if closed.
  bool send_fd_chunk(Client& client);
  static bool watches_ring(const Client& client) { return client.watch.enable && client.watch.shm; }

  EventLoop& loop_;
  EventLoop::HookId end_of_event_ = 0;
  SocketConfig config_;
  std::string release_;
  CommandHandler on_command_;
  ConnectHandler on_connect_;
  PeerPolicy policy_;
  UniqueFd listen_fd_;
  TimerFd accept_retry_;  // made at construction: it must not need an fd when fds run out
  struct AcceptTrouble {
    std::chrono::steady_clock::time_point since;
    std::chrono::steady_clock::time_point last_logged;
    std::chrono::milliseconds backoff{0};
    std::uint64_t failures = 0;
  };
  std::optional<AcceptTrouble> accept_trouble_;  // set during an episode
  TimerFd linger_timer_;                         // the next closing client's close_by
  std::vector<ClientId> closing_;
  bool owns_path_ = false;
  ClientId next_id_ = 1;
  std::unordered_map<ClientId, std::unique_ptr<Client>> clients_;
  std::uint64_t event_serial_ = 1;  // counts ends of events
  std::vector<ClientId> dead_;
  std::vector<ClientId> pending_;
  // Index: ring version - 1. A version-1 ring (ACS1 records) only while a client from before
  // protocol 1.6 watches one: with both kinds of clients each sample is published twice.
  std::array<std::optional<protocol::SampleRingWriter>, 2> rings_;
  std::array<int, 2> ring_watchers_{};
  SocketBatchSender sender_;
  std::vector<std::vector<iovec>> iov_storage_;  // per batch entry, reused
  std::vector<iovec> flush_iov_;                 // flush()'s own: batch entries may be in flight
  std::vector<SocketWrite> writes_;
  std::vector<Client*> batch_clients_;
  ServerStats stats_;
};

}  // namespace accelcal::daemon
