// Server on a real Unix socket in a temporary directory, driven by run_once in the test's own
// thread: the command handler is the test's, so what a handler may observe (nothing written,
// nobody freed before the end of the event) is checked from inside it.
#include "daemon/server.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "common/temp_dir.hpp"
#include "daemon/event_loop.hpp"
#include "log_capture.hpp"
#include "protocol/connection.hpp"

namespace accelcal::daemon {
namespace {

using namespace std::chrono_literals;

class ServerTest : public ::testing::Test {
 protected:
  ServerTest() {
    config_.path = (dir_ / "accelcald.sock").string();
    config_.queue_messages = 8;
  }

  Server& server() {
    if (!server_)
      server_.emplace(loop_, config_, "test", [this](ClientId id, const protocol::Command& c) {
        ++commands_;
        if (handler_)
          handler_(id, c);
      });
    return *server_;
  }

  UniqueFd connect_raw() {
    server();
    UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, config_.path.c_str(), sizeof address.sun_path - 1);
    EXPECT_EQ(::connect(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address), 0)
        << std::strerror(errno);
    return fd;
  }

  protocol::Connection connect() {
    return protocol::Connection::adopt(connect_raw(), "test client");
  }

  // Turns the loop until `done` holds (at most ~2 s); returns whether it did.
  bool pump_until(const std::function<bool()>& done) {
    for (int i = 0; i < 200; ++i) {
      if (done())  // once: `done` may consume what it waits for
        return true;
      loop_.run_once(10);
    }
    return false;
  }

  // Turns the loop for `how_long` of wall time, whatever happens.
  void pump_for(std::chrono::milliseconds how_long) {
    const auto until = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < until)
      loop_.run_once(10);
  }

  static void send_all(int fd, const std::string& text) {
    ASSERT_EQ(::send(fd, text.data(), text.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(text.size()));
  }

  accelcal::test::TempDir dir_{"accelcal-server"};
  EventLoop loop_;
  SocketConfig config_;
  std::optional<Server> server_;
  std::function<void(ClientId, const protocol::Command&)> handler_;
  int commands_ = 0;
};

TEST_F(ServerTest, RepliesQueuedByAHandlerAreWrittenAtTheEndOfTheEvent) {
  auto client = connect();
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 1; }));
  ASSERT_TRUE(client.read_until<protocol::Version>(1s));
  ssize_t seen_inside = 0;
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{"reply"});
    server().broadcast(protocol::ErrorMessage{"to watchers"});
    std::array<char, 64> buffer{};
    seen_inside = ::recv(client.fd(), buffer.data(), buffer.size(), MSG_DONTWAIT);
  };
  client.send_line("?STATUS;\n");
  ASSERT_TRUE(pump_until([&] { return commands_ == 1; }));
  EXPECT_EQ(seen_inside, -1) << "the reply was written inside the handler";
  const auto reply = client.read_until<protocol::ErrorMessage>(1s);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->message, "reply");
}

// Issue 15 item 1: a client that sends a command and closes at once was freed while its own
// command was being handled (the reply's failed write closed and reaped it inside send()).
TEST_F(ServerTest, ClientClosingRightAfterItsCommandIsForgottenOnlyAfterTheEvent) {
  int count_inside = -1;
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{"reply"});
    server().broadcast(protocol::ErrorMessage{"to watchers"});
    server().send(id, protocol::ErrorMessage{"second reply"});
    count_inside = server().client_count();
  };
  for (int round = 0; round < 20; ++round) {
    {
      UniqueFd fd = connect_raw();
      ASSERT_TRUE(pump_until([&] { return server().client_count() == 1; }));  // greeted
      send_all(fd.get(), "?STATUS;\n");
    }  // closed at once: the command and the EOF arrive in one event
    ASSERT_TRUE(pump_until([&] { return commands_ == round + 1 && server().client_count() == 0; }))
        << "round " << round;
    EXPECT_EQ(count_inside, 1) << "the client was closed and reaped inside the handler";
  }
  // The server goes on serving.
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{"still here"});
  };
  auto client = connect();
  client.send_line("?STATUS;\n");
  std::optional<protocol::ErrorMessage> reply;
  ASSERT_TRUE(pump_until(
      [&] { return (reply = client.read_until<protocol::ErrorMessage>(20ms)).has_value(); }));
  EXPECT_EQ(reply->message, "still here");
}

// Issue 15 item 1, second path: a client that pipelines commands without reading fills its
// queue; it is closed for that, and reaped only after the event that closed it.
TEST_F(ServerTest, ClientThatDoesNotReadItsRepliesIsClosedForAFullQueue) {
  const std::string big(4000, 'x');
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{big});
  };
  auto reader = connect();
  UniqueFd stalled = connect_raw();
  const int small = 4096;
  ::setsockopt(stalled.get(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 2; }));
  std::string pipelined;
  for (int i = 0; i < 2000; ++i)
    pipelined += "?POLL;\n";
  send_all(stalled.get(), pipelined);
  ASSERT_TRUE(pump_until([&] { return commands_ > 0 && server().client_count() == 1; }));
  // The other client is served as before.
  reader.send_line("?POLL;\n");
  std::optional<protocol::ErrorMessage> reply;
  ASSERT_TRUE(pump_until(
      [&] { return (reply = reader.read_until<protocol::ErrorMessage>(20ms)).has_value(); }));
  EXPECT_EQ(reply->message.size(), big.size());
}

// Lowers this process' open-file limit so that no new fd can be made; restores it when gone.
class NoFreeFds {
 public:
  explicit NoFreeFds(int any_fd) {
    ::getrlimit(RLIMIT_NOFILE, &saved_);
    const int lowest_free = ::fcntl(any_fd, F_DUPFD_CLOEXEC, 0);
    ::close(lowest_free);
    rlimit lowered = saved_;
    lowered.rlim_cur = static_cast<rlim_t>(lowest_free);  // every fd below it is in use
    ::setrlimit(RLIMIT_NOFILE, &lowered);
  }
  ~NoFreeFds() { ::setrlimit(RLIMIT_NOFILE, &saved_); }
  NoFreeFds(const NoFreeFds&) = delete;
  NoFreeFds& operator=(const NoFreeFds&) = delete;

 private:
  rlimit saved_{};
};

// Issue 15 item 3: accept() failing with EMFILE leaves the connection in the backlog and the
// listening socket readable, so the loop called accept() again at once, for ever (95 % CPU and
// 892,000 log lines in 5 s). It now pauses the listening socket with a growing back-off, logs
// the episode once, serves its clients meanwhile and accepts the waiting ones once fds are free.
TEST_F(ServerTest, AcceptOutOfFdsBacksOffLogsOnceAndServesTheWaitingClientsLater) {
  test::LogCapture log;
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{"served"});
  };
  auto connected = connect();
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 1; }));
  ASSERT_TRUE(connected.read_until<protocol::Version>(1s));
  std::vector<UniqueFd> waiting;
  for (int i = 0; i < 3; ++i)
    waiting.emplace_back(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, config_.path.c_str(), sizeof address.sun_path - 1);
  {
    const NoFreeFds no_fds(connected.fd());
    for (const UniqueFd& fd : waiting)  // connect() needs no new fd on this side
      ASSERT_EQ(::connect(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address), 0)
          << std::strerror(errno);
    pump_for(1000ms);
    // Back-off 50, 100, 200, 400 ms: about 5 calls in a second, not one per loop turn.
    EXPECT_GE(server().stats().accept_failures, 1u);
    EXPECT_LE(server().stats().accept_failures, 8u);
    EXPECT_EQ(server().client_count(), 1);
    // The connected client is served during the episode.
    connected.send_line("?STATUS;\n");
    std::optional<protocol::ErrorMessage> reply;
    ASSERT_TRUE(pump_until(
        [&] { return (reply = connected.read_until<protocol::ErrorMessage>(5ms)).has_value(); }));
    EXPECT_EQ(reply->message, "served");
  }
  // Logged once in the episode (read before the loop runs again, so still the episode's log).
  // Not read inside it: UBSan's first check of a stream's vptr there (the istringstream of
  // lines_with) probes memory through a pipe(), which fails without a free fd and is reported
  // as "invalid vptr" (tools/ci/sanitizers.sh).
  EXPECT_EQ(log.lines_with("cannot accept new clients"), 1) << log.text();
  // Fds are free again: the waiting clients are accepted and greeted within the longest pause.
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (server().client_count() < 4 && std::chrono::steady_clock::now() < until)
    loop_.run_once(10);
  EXPECT_EQ(server().client_count(), 4);
  EXPECT_EQ(server().stats().accepted, 4u);
  for (UniqueFd& fd : waiting) {
    auto client = protocol::Connection::adopt(std::move(fd), "waiting client");
    EXPECT_TRUE(client.read_until<protocol::Version>(1s));
  }
  EXPECT_EQ(log.lines_with("accepting clients again"), 1) << log.text();
  EXPECT_EQ(log.lines_with("cannot accept"), 1) << log.text();
}

// Every message on `client` until the server closes it (EOF), at most `timeout` in all.
std::vector<protocol::Message> read_to_eof(protocol::Connection& client,
                                           std::chrono::milliseconds timeout, bool& eof) {
  std::vector<protocol::Message> messages;
  eof = false;
  const auto until = std::chrono::steady_clock::now() + timeout;
  try {
    while (std::chrono::steady_clock::now() < until) {
      if (auto m = client.read(10ms))
        messages.push_back(std::move(*m));
    }
  } catch (const Error&) {
    eof = true;  // Connection reports the server's close as an error
  }
  return messages;
}

// Issue 15 item 7: `printf '?BAD;\n?WATCH=...;\n' | socat - UNIX:...` sends its lines and its
// EOF in one read; the replies were queued, then dropped with the client when the EOF was seen.
TEST_F(ServerTest, RepliesToLinesBeforeAnEofInTheSameReadAreWrittenBeforeTheClose) {
  handler_ = [&](ClientId id, const protocol::Command&) {
    server().send(id, protocol::ErrorMessage{"status reply"});
  };
  UniqueFd fd = connect_raw();
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 1; }));
  send_all(fd.get(), "?BOGUS;\n?WATCH={\"enable\":true};\n?STATUS;\n");
  ASSERT_EQ(::shutdown(fd.get(), SHUT_WR), 0);  // all it will send; it still reads
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 0; }));
  auto client = protocol::Connection::adopt(std::move(fd), "half-closed client");
  bool eof = false;
  const auto messages = read_to_eof(client, 2s, eof);
  EXPECT_TRUE(eof);
  ASSERT_EQ(messages.size(), 4u);  // VERSION, the bad command's ERROR, WATCH, the reply
  EXPECT_TRUE(std::holds_alternative<protocol::Version>(messages[0]));
  const auto* bad = std::get_if<protocol::ErrorMessage>(&messages[1]);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->message.find("bad command"), std::string::npos) << bad->message;
  const auto* watch = std::get_if<protocol::Watch>(&messages[2]);
  ASSERT_TRUE(watch);
  EXPECT_TRUE(watch->enable);
  const auto* reply = std::get_if<protocol::ErrorMessage>(&messages[3]);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->message, "status reply");
  EXPECT_EQ(server().watcher_count(), 0);  // a closing client gets no samples
}

// Issue 15 item 7: the queue limit was counted before any write, so a client that pipelines
// more commands than queue_messages + 256 in one read was dropped for "queue full" although it
// reads everything (780 lines here; the limit is 8 + 256).
TEST_F(ServerTest, ClientPipeliningManyBadLinesIsAnsweredAndNotDropped) {
  auto client = connect();
  ASSERT_TRUE(pump_until([&] { return server().client_count() == 1; }));
  ASSERT_TRUE(client.read_until<protocol::Version>(1s));
  constexpr int kLines = 780;
  std::string pipelined;
  for (int i = 0; i < kLines; ++i)
    pipelined += "?NOSUCH;\n";
  send_all(client.fd(), pipelined);
  int errors = 0;
  ASSERT_TRUE(pump_until([&] {
    while (auto m = client.read(1ms))
      errors += std::holds_alternative<protocol::ErrorMessage>(*m) ? 1 : 0;
    return errors == kLines;
  })) << errors
      << " replies";
  EXPECT_EQ(server().client_count(), 1);
  EXPECT_EQ(server().stats().bad_commands, static_cast<std::uint64_t>(kLines));
}

}  // namespace
}  // namespace accelcal::daemon
