// ?WATCH={"shm":true} against the real daemon: the shared-memory ring arrives as a memfd with
// SAMPLE_RING, carries the same samples as the socket, in order, to several readers at once,
// and a ring watcher gets no SAMPLE on its socket.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "accelcal/error.hpp"
#include "daemon_process.hpp"
#include "protocol/sample_ring.hpp"

namespace accelcal::test {
namespace {

protocol::SampleRingReader open_ring(protocol::Connection& c) {
  c.send_line("?WATCH={\"enable\":true,\"shm\":true};\n");
  const auto echo = wait_for<protocol::Watch>(c, 5s);
  EXPECT_TRUE(echo && echo->shm);
  const auto offer = wait_for<protocol::SampleRing>(c, 5s);
  EXPECT_TRUE(offer);
  auto fd = c.take_received_fd();
  if (!fd)
    throw accelcal::Error("test", "SAMPLE_RING came without its fd");
  protocol::SampleRingReader ring(std::move(*fd));
  EXPECT_EQ(ring.capacity(), offer->capacity);
  EXPECT_EQ(offer->record_size, sizeof(protocol::BinarySample));
  return ring;
}

TEST(DaemonRing, TwoReadersSeeTheSocketsSamplesInOrder) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto a = daemon.connect();
  auto b = daemon.connect();
  auto socket_watcher = daemon.connect();
  auto ring_a = open_ring(a);
  auto ring_b = open_ring(b);
  socket_watcher.send_line("?WATCH={\"enable\":true,\"raw\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(socket_watcher, 5s));

  // Socket samples by sequence number, to compare with what the ring says.
  std::vector<protocol::Sample> by_socket;
  for (int i = 0; i < 60; ++i) {
    auto s = wait_for<protocol::Sample>(socket_watcher, 5s);
    ASSERT_TRUE(s) << daemon.log();
    by_socket.push_back(*s);
  }
  for (auto* ring : {&ring_a, &ring_b}) {
    std::optional<std::uint64_t> last;
    int matched = 0;
    for (int i = 0; i < 60; ++i) {
      const auto record = ring->next(5s);
      ASSERT_TRUE(record) << daemon.log();
      if (last) {
        EXPECT_EQ(record->seq, *last + 1) << "the ring skipped or repeated a sample";
      }
      last = record->seq;
      const double g = std::hypot(record->raw_g[0], record->raw_g[1], record->raw_g[2]);
      EXPECT_NEAR(g, 1.0, 0.15);  // an uncalibrated MPU6050 reads within ~10 % of 1 g
      for (const auto& s : by_socket) {
        if (s.seq != record->seq)
          continue;
        ++matched;
        for (int axis = 0; axis < 3; ++axis) {
          EXPECT_NEAR(record->acc_mps2[axis], s.acc_mps2[axis], 1e-4);  // float vs JSON text
          EXPECT_NEAR(record->raw_g[axis], (*s.raw_g)[axis], 1e-5);
        }
        EXPECT_EQ(record->t_mono_ns, s.t_mono_ns);
      }
    }
    EXPECT_GT(matched, 0) << "ring and socket never carried the same sample";
    EXPECT_EQ(ring->lost(), 0u);
  }
  // The ring watchers got their samples from the ring only: none on their sockets.
  EXPECT_FALSE(wait_for<protocol::Sample>(a, 300ms));
  a.send_line("?STATUS;\n");
  EXPECT_TRUE(wait_for<protocol::Status>(a, 5s)) << "other objects still come on the socket";
}

}  // namespace
}  // namespace accelcal::test
