#include "daemon/server.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <grp.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "accelcal/error.hpp"
#include "protocol/binary_sample.hpp"
#include "protocol/codec.hpp"

namespace accelcal::daemon {

namespace {

sockaddr_un socket_address(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path)
    throw Error("[socket] path", "\"" + path + "\" is too long for a Unix socket");
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// A socket file left by a daemon that died is replaced; one that still answers is not.
void remove_stale_socket(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0)
    return;
  if (!S_ISSOCK(st.st_mode))
    throw Error(path, "exists and is not a socket; not replacing it");
  UniqueFd probe(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  const sockaddr_un address = socket_address(path);
  if (::connect(probe.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0)
    throw Error(path, "another accelcald is already listening here");
  ::unlink(path.c_str());
}

UniqueFd bind_socket(const SocketConfig& config, const PeerPolicy& policy) {
  remove_stale_socket(config.path);
  UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd)
    throw SystemError(config.path, "cannot create socket", errno);
  const sockaddr_un address = socket_address(config.path);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    throw SystemError(config.path, "cannot bind (does the directory exist?)", errno);
  if (::chmod(config.path.c_str(), config.mode) != 0)
    throw SystemError(config.path, fmt::format("cannot set mode {:04o}", config.mode), errno);
  if (policy.group_id() &&
      ::chown(config.path.c_str(), static_cast<uid_t>(-1), *policy.group_id()) != 0)
    throw SystemError(config.path, "cannot give the socket to group " + policy.group_name(), errno);
  if (::listen(fd.get(), 64) != 0)
    throw SystemError(config.path, "cannot listen", errno);
  return fd;
}

constexpr std::size_t kMaxIov = 64;
// accept() out of resources: the listening socket's first pause, its longest, and how often a
// lasting episode is logged again.
constexpr std::chrono::milliseconds kAcceptFirstPause{50};
constexpr std::chrono::milliseconds kAcceptMaxPause{2000};
constexpr std::chrono::seconds kAcceptLogInterval{60};

// How long a closing client (EOF received, or dropped for not reading) may take to read what it
// was last sent before its socket is closed anyway.
constexpr std::chrono::seconds kCloseLinger{10};

// Errors of one pending connection (it is gone; the next one may be fine).
bool is_per_connection_error(int error) {
  return error == ECONNABORTED || error == EPROTO || error == EPERM || error == EINTR;
}
// Control messages are never dropped, but a client that lets this many pile up is gone.
constexpr std::size_t kControlSlack = 256;

}  // namespace

Server::Server(EventLoop& loop, const SocketConfig& config, std::string release,
               CommandHandler on_command, std::optional<int> inherited_fd)
    : loop_(loop),
      config_(config),
      release_(std::move(release)),
      on_command_(std::move(on_command)),
      policy_(config.group),
      sender_(config.io_uring) {
  if (sender_.uses_io_uring())
    spdlog::debug("client writes batched through io_uring");
  else
    spdlog::info("client writes: one sendmsg each ({})", sender_.fallback_reason());
  if (inherited_fd) {
    listen_fd_.reset(*inherited_fd);
    if (::fcntl(listen_fd_.get(), F_SETFL, O_NONBLOCK) != 0)
      throw SystemError("inherited socket", "cannot make non-blocking", errno);
  } else {
    listen_fd_ = bind_socket(config_, policy_);
    owns_path_ = true;
  }
  loop_.add_fd(
      listen_fd_.get(), EPOLLIN, [this](std::uint32_t) { accept_clients(); },
      "listening socket " + config_.path);
  loop_.add_fd(
      accept_retry_.fd(), EPOLLIN, [this](std::uint32_t) { resume_accepting(); },
      "accept retry timer");
  loop_.add_fd(
      linger_timer_.fd(), EPOLLIN, [this](std::uint32_t) { close_lingering(); },
      "closing clients timer");
  end_of_event_ = loop_.add_end_of_event([this] { finish_event(); });
}

Server::~Server() {
  loop_.remove_end_of_event(end_of_event_);
  for (auto& [id, client] : clients_) {
    if (!client->dead)
      loop_.remove_fd(client->fd.get());
  }
  loop_.remove_fd(listen_fd_.get());
  loop_.remove_fd(accept_retry_.fd());
  loop_.remove_fd(linger_timer_.fd());
  if (owns_path_)
    ::unlink(config_.path.c_str());
}

void Server::update_limits(const SocketConfig& config) {
  if (config.group != policy_.group_name()) {
    PeerPolicy next(config.group);  // throws for an unknown group: nothing changed yet
    if (owns_path_) {
      const gid_t gid = next.group_id().value_or(::getegid());
      if (::chown(config_.path.c_str(), static_cast<uid_t>(-1), gid) != 0)
        throw SystemError(config_.path,
                          "cannot give the socket to group " +
                              (config.group.empty() ? std::string("of the daemon") : config.group),
                          errno);
    }
    spdlog::info("{}: control commands now need root{}", config_.path,
                 config.group.empty() ? std::string() : " or group " + config.group);
    policy_ = std::move(next);
  }
  const std::string path = config_.path;
  config_ = config;
  config_.path = path;  // the socket is not moved by a reload
}

std::vector<std::pair<std::string, std::uint64_t>> Server::named_counters() const {
  static_assert(sizeof(ServerStats) == 6 * sizeof(std::uint64_t),
                "a counter was added to ServerStats: name it here and in docs/protocol.md");
  return {{"accepted", stats_.accepted},
          {"refused_full", stats_.refused_full},
          {"dropped_samples", stats_.dropped_samples},
          {"disconnected_slow", stats_.disconnected_slow},
          {"bad_commands", stats_.bad_commands},
          {"accept_failures", stats_.accept_failures},
          {"write_calls", sender_.system_calls()}};
}

int Server::client_count() const {
  return static_cast<int>(clients_.size() - dead_.size());
}

int Server::watcher_count() const {
  int n = 0;
  for (const auto& [id, client] : clients_)
    n += client->watch.enable && !client->dead ? 1 : 0;
  return n;
}

void Server::accept_clients() {
  for (;;) {
    UniqueFd fd(::accept4(listen_fd_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd) {
      const int error = errno;
      if (error == EAGAIN || error == EWOULDBLOCK)
        return;
      if (is_per_connection_error(error))
        continue;
      accept_failed(error);
      return;
    }
    if (accept_trouble_) {
      const auto lasted =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - accept_trouble_->since);
      spdlog::info("{}: accepting clients again after {:.1f} s ({} failed accept calls)",
                   config_.path, lasted.count(), accept_trouble_->failures);
      accept_trouble_.reset();
    }
    if (client_count() >= config_.max_clients) {
      ++stats_.refused_full;
      const std::string line = protocol::encode(protocol::ErrorMessage{fmt::format(
          "too many clients (max_clients = {}); try again later", config_.max_clients)});
      [[maybe_unused]] auto n = ::send(fd.get(), line.data(), line.size(), MSG_NOSIGNAL);
      continue;
    }
    auto client = std::make_unique<Client>();
    client->id = next_id_++;
    try {
      client->peer = peer_credentials(fd.get());
      client->peer_known = true;
    } catch (const Error& e) {
      spdlog::warn("{}", e.what());
    }
    client->fd = std::move(fd);
    const ClientId id = client->id;
    const int raw_fd = client->fd.get();
    loop_.add_fd(
        raw_fd, EPOLLIN | EPOLLRDHUP,
        [this, id](std::uint32_t events) { on_client_event(id, events); },
        fmt::format("client {}", id),
        [this, id](const std::string&) { close_client(id, "closed after an internal error"); });
    Client& ref = *client;
    clients_.emplace(id, std::move(client));
    ++stats_.accepted;
    spdlog::debug("client {} connected (pid {}, uid {}, gid {}, {} supplementary groups{})", id,
                  ref.peer.pid, ref.peer.uid, ref.peer.gid, ref.peer.groups.size(),
                  ref.peer_known && policy_.allows_control(ref.peer) ? ", may calibrate" : "");
    send_now(ref, protocol::Version{release_});
    if (on_connect_)
      on_connect_(id);
  }
}

void Server::accept_failed(int error) {
  ++stats_.accept_failures;
  const auto now = std::chrono::steady_clock::now();
  if (!accept_trouble_) {
    accept_trouble_ = AcceptTrouble{now, now, kAcceptFirstPause, 0};
    spdlog::warn(
        "{}: cannot accept new clients: {} ({} connected); retrying from every {} ms to every {} "
        "s while this lasts",
        config_.path, std::strerror(error), client_count(), kAcceptFirstPause.count(),
        std::chrono::duration<double>(kAcceptMaxPause).count());
  } else {
    accept_trouble_->backoff = std::min(accept_trouble_->backoff * 2, kAcceptMaxPause);
    if (now - accept_trouble_->last_logged >= kAcceptLogInterval) {
      accept_trouble_->last_logged = now;
      spdlog::warn("{}: still cannot accept new clients: {} ({} failed calls in {:.0f} s)",
                   config_.path, std::strerror(error), accept_trouble_->failures + 1,
                   std::chrono::duration<double>(now - accept_trouble_->since).count());
    }
  }
  ++accept_trouble_->failures;
  // Out of the loop until the timer: the pending connection keeps the socket readable.
  loop_.modify_fd(listen_fd_.get(), 0);
  accept_retry_.arm(accept_trouble_->backoff, std::chrono::nanoseconds(0));
}

void Server::resume_accepting() {
  accept_retry_.consume();
  loop_.modify_fd(listen_fd_.get(), EPOLLIN);
}

void Server::on_client_event(ClientId id, std::uint32_t events) {
  const auto it = clients_.find(id);
  if (it == clients_.end() || it->second->dead)
    return;
  Client& client = *it->second;
  if (events & EPOLLIN)
    read_from(client);
  if (!client.dead && (events & (EPOLLHUP | EPOLLERR)))
    close_client(id, "hung up");
  if (!client.dead && (events & EPOLLOUT))
    flush(client);
}

void Server::finish_event() {
  ++event_serial_;
  flush_pending();
  if (!closing_.empty())
    close_flushed();
  reap();
}

void Server::reap() {
  for (const ClientId id : dead_)
    clients_.erase(id);
  dead_.clear();
}

bool Server::read_from(Client& client) {
  std::array<char, 4096> buffer{};
  for (int rounds = 0; rounds < 16; ++rounds) {  // bounded: a flooding client yields the loop
    const ssize_t n = ::recv(client.fd.get(), buffer.data(), buffer.size(), 0);
    if (n == 0) {
      // It sent all it will (perhaps shutdown(SHUT_WR)) but may still read: the replies to
      // what it sent go out before the socket is closed.
      close_after_flush(client, "disconnected");
      return false;
    }
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK)
        return true;
      if (errno == EINTR)
        continue;
      close_client(client.id, "read error");
      return false;
    }
    std::string_view data(buffer.data(), static_cast<std::size_t>(n));
    while (!data.empty()) {
      const auto newline = data.find('\n');
      const std::string_view piece = data.substr(0, newline);
      if (!client.discarding)
        client.input.append(piece);
      if (client.input.size() > config_.max_line) {
        ++stats_.bad_commands;
        client.input.clear();
        client.discarding = true;
        send_now(client,
                 protocol::ErrorMessage{fmt::format(
                     "command longer than {} bytes (max_line); ignored", config_.max_line)});
        if (client.dead)
          return false;
      }
      if (newline == std::string_view::npos)
        break;
      data.remove_prefix(newline + 1);
      if (client.discarding) {
        client.discarding = false;
        continue;
      }
      const std::string line = std::move(client.input);
      client.input.clear();
      handle_line(client, line);
      if (client.dead)
        return false;
    }
  }
  return true;
}

void Server::handle_line(Client& client, std::string_view line) {
  if (!line.empty() && line.back() == '\r')
    line.remove_suffix(1);
  if (line.find_first_not_of(" \t") == std::string_view::npos)
    return;  // blank lines are allowed (e.g. telnet)
  protocol::Command command;
  try {
    command = protocol::parse_command(line);
  } catch (const Error& e) {
    ++stats_.bad_commands;
    send_now(client, protocol::ErrorMessage{fmt::format("bad command: {}", e.what())});
    return;
  }
  if (command.kind == protocol::CommandKind::kWatch) {
    leave_ring(client);
    client.watch = command.watch;
    if (watches_ring(client))
      offer_ring(client);
    else
      send_now(client, client.watch);
    return;
  }
  // Decided now, not at connect: a reload that changes [socket] group applies at once.
  if (protocol::is_control(command.kind) &&
      !(client.peer_known && policy_.allows_control(client.peer))) {
    send_now(
        client,
        protocol::ErrorMessage{fmt::format(
            "permission denied: ?{}; needs root{}", protocol::command_name(command.kind),
            policy_.group_name().empty() ? std::string() : " or group " + policy_.group_name())});
    return;
  }
  on_command_(client.id, command);
}

void Server::send_now(Client& client, const protocol::Message& message) {
  enqueue(client, Chunk{std::make_shared<const std::string>(protocol::encode(message)), false});
}

void Server::offer_ring(Client& client) {
  const auto index = static_cast<std::size_t>(client.watch.shm - 1);
  auto& ring = rings_.at(index);
  if (!ring) {
    try {
      ring.emplace(protocol::kSampleRingDefaultCapacity,
                   client.watch.shm == protocol::kBinaryRecordV2 ? protocol::ring_layout::kSlotsV2
                                                                 : protocol::ring_layout::kSlotsV1);
    } catch (const Error& e) {
      spdlog::warn("shared-memory sample ring: {}", e.what());
      client.watch.shm = 0;
      send_now(client, client.watch);
      send_now(client, protocol::ErrorMessage{fmt::format(
                           "no shared-memory ring ({}); samples come on the socket", e.what())});
      return;
    }
  }
  ++ring_watchers_[index];
  send_now(client, client.watch);
  const protocol::SampleRing offer{ring->capacity(), ring->format().record_size,
                                   ring->size_bytes()};
  enqueue(client,
          Chunk{std::make_shared<const std::string>(protocol::encode(offer)), false, ring->fd()});
}

void Server::leave_ring(const Client& client) {
  if (watches_ring(client))
    --ring_watchers_.at(static_cast<std::size_t>(client.watch.shm - 1));
}

bool Server::send_fd_chunk(Client& client) {
  Chunk& chunk = client.queue.front();
  iovec iov{const_cast<char*>(chunk.bytes->data()), chunk.bytes->size()};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(int))> control{};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control.data();
  msg.msg_controllen = control.size();
  cmsghdr* header = CMSG_FIRSTHDR(&msg);
  header->cmsg_level = SOL_SOCKET;
  header->cmsg_type = SCM_RIGHTS;
  header->cmsg_len = CMSG_LEN(sizeof(int));
  std::memcpy(CMSG_DATA(header), &chunk.passes_fd, sizeof(int));
  ssize_t n = 0;
  do {
    n = ::sendmsg(client.fd.get(), &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n > 0)
    chunk.passes_fd = -1;  // the fd went with the first byte; the rest is plain bytes
  return account_write(client, n < 0 ? -errno : n);
}

void Server::send(ClientId id, const protocol::Message& message) {
  const auto it = clients_.find(id);
  if (it != clients_.end() && !it->second->dead)
    send_now(*it->second, message);
}

void Server::broadcast(const protocol::Message& message) {
  auto bytes = std::make_shared<const std::string>(protocol::encode(message));
  for (auto& [id, client] : clients_) {
    if (client->watch.enable && !client->dead)
      enqueue(*client, Chunk{bytes, false});
  }
}

void Server::publish_sample(const protocol::Sample& sample) {
  // Every binary form (ring or socket, either version) is made from one ACS2 record.
  std::optional<protocol::BinarySample> record;
  const auto record_of_sample = [&]() -> const protocol::BinarySample& {
    if (!record)
      record = protocol::to_binary(sample, sample.raw_g.value_or(protocol::Vector3{}),
                                   sample.gyro_raw_rad_s.value_or(protocol::Vector3{}));
    return *record;
  };
  for (std::size_t i = 0; i < rings_.size(); ++i) {
    if (ring_watchers_[i] > 0)  // one write and one FUTEX_WAKE, whatever the number of readers
      rings_[i]->publish(record_of_sample());
  }
  // One encoding per form: JSON with or without raw and tilt, binary of either version.
  std::array<std::shared_ptr<const std::string>, 4> json_forms;
  std::array<std::shared_ptr<const std::string>, 2> binary_forms;
  std::vector<ClientId> slow;
  for (auto& [id, client_ptr] : clients_) {
    Client& client = *client_ptr;
    if (!client.watch.enable || client.dead || client.watch.shm)
      continue;
    // The limit is on what earlier events left unwritten: the samples of this event (a FIFO
    // batch) are all queued, and the end of the event writes them with the rest.
    if (client.batch_event != event_serial_) {
      client.batch_event = event_serial_;
      client.batch_samples = 0;
    }
    const std::size_t backlog =
        client.queued_samples - std::min(client.queued_samples, client.batch_samples);
    if (backlog >= config_.queue_messages) {
      ++client.dropped_since_notice;
      ++client.dropped_total;
      ++stats_.dropped_samples;
      if (++client.dropped_in_a_row >= config_.drop_limit)
        slow.push_back(id);
      continue;
    }
    if (client.dropped_since_notice > 0) {
      // The client reads again: tell it what it missed before the next sample.
      const protocol::Overflow notice{client.dropped_since_notice, client.dropped_total};
      client.dropped_since_notice = 0;
      client.queue.push_back(
          Chunk{std::make_shared<const std::string>(protocol::encode(notice)), false});
    }
    client.dropped_in_a_row = 0;
    std::shared_ptr<const std::string>* bytes =
        client.watch.binary
            ? &binary_forms.at(static_cast<std::size_t>(client.watch.binary - 1))
            : &json_forms[(client.watch.raw ? 1u : 0u) + (client.watch.tilt ? 2u : 0u)];
    if (!*bytes) {
      if (client.watch.binary == protocol::kBinaryRecordV2) {
        const protocol::BinarySample& v2 = record_of_sample();
        *bytes = std::make_shared<const std::string>(reinterpret_cast<const char*>(&v2), sizeof v2);
      } else if (client.watch.binary == protocol::kBinaryRecordV1) {
        const auto v1 = protocol::to_binary_v1(record_of_sample());
        *bytes = std::make_shared<const std::string>(reinterpret_cast<const char*>(v1.data()),
                                                     v1.size());
      } else {
        std::string text;
        text.reserve(256);
        protocol::append_sample(sample, text, client.watch.raw, client.watch.tilt);
        *bytes = std::make_shared<const std::string>(std::move(text));
      }
    }
    enqueue(client, Chunk{*bytes, true});
    ++client.batch_samples;
  }
  for (const ClientId id : slow) {
    ++stats_.disconnected_slow;
    drop_slow_client(*clients_.at(id));
  }
}

void Server::enqueue(Client& client, Chunk chunk) {
  const std::size_t limit = config_.queue_messages + kControlSlack;
  if (!chunk.is_sample && client.queue.size() >= limit) {
    // A client that pipelines many commands fills its queue within one event; what its socket
    // takes now is not a backlog, so the limit counts what is left after trying to write.
    flush(client);
    if (client.dead)
      return;
    if (client.queue.size() >= limit) {
      close_client(client.id, "not reading (queue full)");
      return;
    }
  }
  client.queued_samples += chunk.is_sample ? 1 : 0;
  client.queue.push_back(std::move(chunk));
  if (!client.writable_wanted && !client.pending) {
    client.pending = true;  // written at the end of this event, with every other client
    pending_.push_back(client.id);
  }
}

std::span<const iovec> Server::gather(Client& client, std::vector<iovec>& storage) {
  storage.clear();
  // Stops before a chunk that carries an fd: that one goes alone (send_fd_chunk).
  for (auto it = client.queue.begin();
       it != client.queue.end() && storage.size() < kMaxIov && it->passes_fd < 0; ++it) {
    const std::size_t skip = storage.empty() ? client.offset : 0;
    storage.push_back(iovec{const_cast<char*>(it->bytes->data() + skip), it->bytes->size() - skip});
  }
  return storage;
}

bool Server::account_write(Client& client, ssize_t result) {
  if (result < 0) {
    if (result == -EAGAIN || result == -EWOULDBLOCK || result == -EINTR)
      return true;  // full: the caller waits for EPOLLOUT
    close_client(client.id, "write error");
    return false;
  }
  std::size_t written = static_cast<std::size_t>(result);
  while (written > 0 && !client.queue.empty()) {
    const std::size_t left = client.queue.front().bytes->size() - client.offset;
    if (written < left) {
      client.offset += written;
      written = 0;
    } else {
      written -= left;
      client.offset = 0;
      client.queued_samples -= client.queue.front().is_sample ? 1 : 0;
      client.queue.pop_front();
    }
  }
  return true;
}

void Server::want_writable(Client& client, bool want) {
  if (want != client.writable_wanted) {
    client.writable_wanted = want;
    loop_.modify_fd(client.fd.get(),
                    (client.closing ? 0u : EPOLLIN | EPOLLRDHUP) | (want ? EPOLLOUT : 0u));
  }
}

bool Server::flush(Client& client) {
  while (!client.queue.empty()) {
    if (client.queue.front().passes_fd >= 0) {
      const std::size_t before = client.queue.size();
      if (!send_fd_chunk(client))
        return false;
      if (client.queue.size() == before && client.queue.front().passes_fd >= 0)
        break;  // full
      continue;
    }
    SocketWrite write{client.fd.get(), gather(client, flush_iov_)};
    sender_.send_all(std::span(&write, 1));
    if (!account_write(client, write.result))
      return false;
    if (write.result < 0)
      break;  // full
  }
  want_writable(client, !client.queue.empty());
  if (client.closing && client.queue.empty()) {
    close_client(client.id, client.closing_why);
    return false;
  }
  return true;
}

void Server::flush_pending() {
  while (!pending_.empty()) {
    batch_clients_.clear();
    writes_.clear();
    for (const ClientId id : pending_) {
      const auto it = clients_.find(id);
      if (it == clients_.end())
        continue;
      Client& client = *it->second;
      client.pending = false;
      if (client.dead || client.writable_wanted || client.queue.empty())
        continue;
      if (client.queue.front().passes_fd >= 0) {
        flush(client);  // rare (SAMPLE_RING, once per ring watcher): its own sendmsg with the fd
        continue;
      }
      if (iov_storage_.size() <= writes_.size())
        iov_storage_.emplace_back();
      writes_.push_back(SocketWrite{client.fd.get(), gather(client, iov_storage_[writes_.size()])});
      batch_clients_.push_back(&client);
    }
    pending_.clear();
    sender_.send_all(writes_);
    for (std::size_t i = 0; i < writes_.size(); ++i) {
      Client& client = *batch_clients_[i];
      if (!account_write(client, writes_[i].result) || client.queue.empty())
        continue;
      if (writes_[i].result < 0) {
        want_writable(client, true);  // full: the rest goes from on_client_event's EPOLLOUT
      } else {
        // Taken, but more is queued (a partial write, or over kMaxIov chunks): try again in
        // the next round; a socket that is really full then answers EAGAIN.
        client.pending = true;
        pending_.push_back(client.id);
      }
    }
  }
}

void Server::close_client(ClientId id, const char* why) {
  const auto it = clients_.find(id);
  if (it == clients_.end() || it->second->dead)
    return;
  Client& client = *it->second;
  client.dead = true;
  leave_ring(client);
  dead_.push_back(id);
  if (client.dropped_total > 0)
    spdlog::info("client {} {} ({} samples dropped)", id, why, client.dropped_total);
  else
    spdlog::debug("client {} {}", id, why);
  loop_.remove_fd(client.fd.get());
  client.fd.reset();
}

void Server::close_after_flush(Client& client, const char* why) {
  if (client.dead || client.closing)
    return;
  if (client.queue.empty()) {
    close_client(client.id, why);
    return;
  }
  leave_ring(client);
  client.watch.enable = false;  // no more samples or broadcasts
  client.closing = true;
  client.closing_why = why;
  client.close_by = std::chrono::steady_clock::now() + kCloseLinger;
  loop_.modify_fd(client.fd.get(), client.writable_wanted ? EPOLLOUT : 0u);
  if (closing_.empty())
    linger_timer_.arm(kCloseLinger, std::chrono::nanoseconds(0));
  closing_.push_back(client.id);
}

void Server::close_flushed() {
  std::erase_if(closing_, [this](ClientId id) {
    const auto it = clients_.find(id);
    if (it == clients_.end() || it->second->dead)
      return true;
    if (!it->second->queue.empty())
      return false;
    close_client(id, it->second->closing_why);
    return true;
  });
}

void Server::close_lingering() {
  linger_timer_.consume();
  const auto now = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> next;
  std::erase_if(closing_, [&](ClientId id) {
    const auto it = clients_.find(id);
    if (it == clients_.end() || it->second->dead)
      return true;
    Client& client = *it->second;
    if (client.close_by <= now) {
      spdlog::debug("client {}: its last {} messages were not read in {} s", id,
                    client.queue.size(), kCloseLinger.count());
      close_client(id, client.closing_why);
      return true;
    }
    next = next ? std::min(*next, client.close_by) : client.close_by;
    return false;
  });
  if (next)
    linger_timer_.arm(std::max<std::chrono::nanoseconds>(*next - now, std::chrono::milliseconds(1)),
                      std::chrono::nanoseconds(0));
}

void Server::drop_slow_client(Client& client) {
  // Samples not yet begun are dropped (a partly written chunk must be finished, or the stream
  // would be cut inside a line); the notice and the reason then come next.
  std::deque<Chunk> kept;
  bool first = true;
  for (Chunk& chunk : client.queue) {
    const bool begun = first && client.offset > 0;
    first = false;
    if (chunk.is_sample && !begun) {
      ++client.dropped_since_notice;
      ++client.dropped_total;
      ++stats_.dropped_samples;
      --client.queued_samples;
      continue;
    }
    kept.push_back(std::move(chunk));
  }
  client.queue = std::move(kept);
  enqueue(client, Chunk{std::make_shared<const std::string>(protocol::encode(
                            protocol::Overflow{client.dropped_since_notice, client.dropped_total})),
                        false});
  client.dropped_since_notice = 0;
  send_now(client, protocol::ErrorMessage{fmt::format(
                       "disconnected: not reading ({} samples lost in a row, drop_limit)",
                       client.dropped_in_a_row)});
  close_after_flush(client, "not reading (drop_limit reached)");
}

}  // namespace accelcal::daemon
