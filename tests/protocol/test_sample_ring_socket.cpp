// Handing the ring to a client: the SAMPLE_RING object and WATCH's shm flag through the codec,
// and the memfd as SCM_RIGHTS over a real socketpair into Connection::take_received_fd().
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include "accelcal/error.hpp"
#include "protocol/codec.hpp"
#include "protocol/command.hpp"
#include "protocol/connection.hpp"
#include "protocol/sample_ring.hpp"

namespace accelcal::protocol {
namespace {

using namespace std::chrono_literals;

TEST(SampleRingMessage, RoundTripsThroughTheCodec) {
  const SampleRing ring{4096, 56, ring_layout::file_size(4096, ring_layout::kSlotsV1)};
  const std::string line = encode(ring);
  EXPECT_NE(line.find(R"("class":"SAMPLE_RING")"), std::string::npos) << line;
  EXPECT_NE(line.find(R"("record_size":56)"), std::string::npos) << line;
  const Message back = decode(line);
  EXPECT_STREQ(class_name(back), "SAMPLE_RING");
  const auto* decoded = std::get_if<SampleRing>(&back);
  ASSERT_NE(decoded, nullptr);
  EXPECT_EQ(decoded->capacity, 4096u);
  EXPECT_EQ(decoded->record_size, 56u);
  EXPECT_EQ(decoded->bytes, 64u + 4096u * 64u);
  EXPECT_THROW(decode(R"({"class":"SAMPLE_RING","capacity":8,"record_size":56})"), Error);
}

TEST(SampleRingMessage, WatchCarriesShm) {
  Command command;
  command.kind = CommandKind::kWatch;
  command.watch.enable = true;
  command.watch.shm = true;
  std::string line = format_command(command);
  line.pop_back();
  EXPECT_TRUE(parse_command(line).watch.shm);
  EXPECT_FALSE(parse_command(R"(?WATCH={"enable":true};)").watch.shm);
  const Message echo = decode(encode(Watch{true, false, false, true}));
  ASSERT_TRUE(std::holds_alternative<Watch>(echo));
  EXPECT_TRUE(std::get<Watch>(echo).shm);
  // A protocol 1.0 daemon's echo has no "shm": read as false.
  const Message old = decode(R"({"class":"WATCH","enable":true,"raw":false,"binary":false})");
  EXPECT_FALSE(std::get<Watch>(old).shm);
}

int open_fd_count() {
  int n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
    ++n;
  return n;
}

// Sends `text` on `socket` with `fds` as SCM_RIGHTS in the same sendmsg, as the daemon does.
void send_with_fds(int socket, std::string_view text, std::initializer_list<int> fds) {
  iovec data{const_cast<char*>(text.data()), text.size()};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(int) * 4)> control{};
  msghdr header{};
  header.msg_iov = &data;
  header.msg_iovlen = 1;
  header.msg_control = control.data();
  header.msg_controllen = CMSG_SPACE(sizeof(int) * fds.size());
  cmsghdr* c = CMSG_FIRSTHDR(&header);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof(int) * fds.size());
  std::memcpy(CMSG_DATA(c), std::data(fds), sizeof(int) * fds.size());
  ASSERT_EQ(::sendmsg(socket, &header, MSG_NOSIGNAL), static_cast<ssize_t>(text.size()));
}

TEST(SampleRingHandOver, MemfdSentWithTheSampleRingLineArrivesAtTheConnection) {
  std::array<int, 2> pair{};
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, pair.data()), 0);
  const UniqueFd daemon_end(pair[0]);
  Connection client = Connection::adopt(UniqueFd(pair[1]), "test socketpair");
  SampleRingWriter writer(64);
  const std::string greeting = encode(Version{"test", kProtocolMajor, kProtocolMinor});
  ASSERT_EQ(::send(daemon_end.get(), greeting.data(), greeting.size(), 0),
            static_cast<ssize_t>(greeting.size()));
  ASSERT_TRUE(client.read_until<Version>(1s));
  EXPECT_FALSE(client.take_received_fd()) << "no fd came with VERSION";
  const std::string reply =
      encode(Watch{true, false, false, true}) +
      encode(SampleRing{writer.capacity(), sizeof(BinarySample), writer.size_bytes()});
  // A second fd in the same message is closed by the connection, not leaked.
  std::array<int, 2> spare{};
  ASSERT_EQ(::pipe2(spare.data(), O_CLOEXEC), 0);
  const int fds_before = open_fd_count();
  send_with_fds(daemon_end.get(), reply, {writer.fd(), spare[0]});
  ::close(spare[0]);
  ::close(spare[1]);

  const auto ring = client.read_until<SampleRing>(1s);
  ASSERT_TRUE(ring);
  EXPECT_EQ(ring->bytes, writer.size_bytes());
  auto fd = client.take_received_fd();
  ASSERT_TRUE(fd);
  EXPECT_FALSE(client.take_received_fd()) << "handed out once";
  EXPECT_EQ(open_fd_count(), fds_before - 2 + 1) << "the received memfd and nothing else";
  EXPECT_TRUE(::fcntl(fd->get(), F_GETFD) & FD_CLOEXEC);

  SampleRingReader reader(std::move(*fd));
  BinarySample record;
  record.seq = 7;
  record.acc_mps2 = {0.5f, -1.5f, 9.75f};
  writer.publish(record);
  const auto got = reader.next(1s);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->seq, 7u);
  EXPECT_EQ(got->acc_mps2[2], 9.75f);
  record.seq = 8;
  writer.publish(record);
  const auto second = reader.next(1s);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->seq, 8u);
}

}  // namespace
}  // namespace accelcal::protocol
