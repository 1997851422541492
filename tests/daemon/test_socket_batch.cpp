// SocketBatchSender on real Unix socket pairs: the io_uring batch and the sendmsg fallback must
// give the same results (bytes, -EAGAIN on a full socket, -EPIPE on a closed peer) and the same
// bytes at the receiving end, in order.
#include "daemon/socket_batch.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <string>
#include <vector>

#include "accelcal/unique_fd.hpp"

namespace accelcal::daemon {
namespace {

struct Pair {
  UniqueFd sender, receiver;
};

Pair make_pair() {
  std::array<int, 2> fds{};
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds.data()), 0);
  return Pair{UniqueFd(fds[0]), UniqueFd(fds[1])};
}

std::string drain(int fd) {
  std::string got;
  std::array<char, 4096> buffer{};
  ssize_t n = 0;
  while ((n = ::recv(fd, buffer.data(), buffer.size(), MSG_DONTWAIT)) > 0)
    got.append(buffer.data(), static_cast<std::size_t>(n));
  return got;
}

iovec view(const std::string& s) {
  return iovec{const_cast<char*>(s.data()), s.size()};
}

class SocketBatch : public ::testing::TestWithParam<bool> {};

TEST_P(SocketBatch, DeliversEveryClientsBytesInOrder) {
  SocketBatchSender sender(GetParam());
  if (GetParam() && !sender.uses_io_uring())
    GTEST_SKIP() << "io_uring unavailable here: " << sender.fallback_reason();
  constexpr int kClients = 300;  // more than one ring's worth of entries
  std::vector<Pair> pairs;
  std::vector<std::array<std::string, 2>> parts;
  std::vector<std::array<iovec, 2>> iovs(kClients);
  std::vector<SocketWrite> writes;
  for (int i = 0; i < kClients; ++i) {
    pairs.push_back(make_pair());
    parts.push_back({"client " + std::to_string(i) + " first;", " second\n"});
  }
  for (int i = 0; i < kClients; ++i) {
    iovs[i] = {view(parts[i][0]), view(parts[i][1])};
    writes.push_back(SocketWrite{pairs[i].sender.get(), iovs[i]});
  }
  const std::uint64_t calls_before = sender.system_calls();
  sender.send_all(writes);
  for (int i = 0; i < kClients; ++i) {
    const std::string expected = parts[i][0] + parts[i][1];
    EXPECT_EQ(writes[i].result, static_cast<ssize_t>(expected.size())) << "client " << i;
    EXPECT_EQ(drain(pairs[i].receiver.get()), expected) << "client " << i;
  }
  const std::uint64_t calls = sender.system_calls() - calls_before;
  if (sender.uses_io_uring())
    EXPECT_EQ(calls, 2u);  // ceil(300 / 256) batches
  else
    EXPECT_EQ(calls, static_cast<std::uint64_t>(kClients));
}

TEST_P(SocketBatch, FullSocketSaysEagainAndClosedPeerSaysEpipe) {
  SocketBatchSender sender(GetParam());
  if (GetParam() && !sender.uses_io_uring())
    GTEST_SKIP() << "io_uring unavailable here: " << sender.fallback_reason();
  Pair full = make_pair(), closed = make_pair(), fine = make_pair();
  const int small = 4096;
  ASSERT_EQ(::setsockopt(full.sender.get(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);
  const std::string block(4096, 'x');
  std::size_t stuffed = 0;
  for (ssize_t n = 0;
       (n = ::send(full.sender.get(), block.data(), block.size(), MSG_DONTWAIT)) > 0;)
    stuffed += static_cast<std::size_t>(n);
  ASSERT_GT(stuffed, 0u);
  closed.receiver.reset();
  const std::string line = "{\"class\":\"SAMPLE\"}\n";
  const std::array<iovec, 1> iov{view(line)};
  std::array<SocketWrite, 3> writes{SocketWrite{full.sender.get(), iov},
                                    SocketWrite{closed.sender.get(), iov},
                                    SocketWrite{fine.sender.get(), iov}};
  sender.send_all(writes);
  EXPECT_EQ(writes[0].result, -EAGAIN);
  EXPECT_EQ(writes[1].result, -EPIPE);
  EXPECT_EQ(writes[2].result, static_cast<ssize_t>(line.size()));
  EXPECT_EQ(drain(full.receiver.get()).size(), stuffed);  // nothing beyond what fitted
  EXPECT_EQ(drain(fine.receiver.get()), line);
}

INSTANTIATE_TEST_SUITE_P(Mechanisms, SocketBatch, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "io_uring" : "sendmsg";
                         });

TEST(SocketBatchSender, DisabledByConfigurationSaysSo) {
  const SocketBatchSender sender(false);
  EXPECT_FALSE(sender.uses_io_uring());
  EXPECT_STREQ(sender.mechanism(), "sendmsg");
  EXPECT_NE(sender.fallback_reason().find("io_uring = false"), std::string::npos);
}

}  // namespace
}  // namespace accelcal::daemon
