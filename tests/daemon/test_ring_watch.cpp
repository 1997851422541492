// ?WATCH={"shm":2} and {"shm":true} against the real daemon with the gyro on: each shared-memory
// ring arrives as a memfd with SAMPLE_RING and carries the same samples as the socket, in
// order, to several readers at once (version 2 with the gyro's rates, version 1 without), and a
// ring watcher gets no SAMPLE on its socket. ?WATCH={"binary":2} brings the same ACS2 records
// on the socket.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "accelcal/error.hpp"
#include "daemon_process.hpp"
#include "protocol/sample_ring.hpp"

namespace accelcal::test {
namespace {

std::string gyro_config(const std::filesystem::path& dir) {
  std::string config = fast_sim_config(dir);
  config.replace(config.find("[sensor]\n"), 9, "[sensor]\ngyro = true\n");
  return config;
}

protocol::SampleRingReader open_ring(protocol::Connection& c, int version) {
  c.send_line(version == 2 ? "?WATCH={\"enable\":true,\"shm\":2};\n"
                           : "?WATCH={\"enable\":true,\"shm\":true};\n");
  const auto echo = wait_for<protocol::Watch>(c, 5s);
  EXPECT_TRUE(echo && echo->shm == version);
  const auto offer = wait_for<protocol::SampleRing>(c, 5s);
  EXPECT_TRUE(offer);
  auto fd = c.take_received_fd();
  if (!fd)
    throw accelcal::Error("test", "SAMPLE_RING came without its fd");
  protocol::SampleRingReader ring(std::move(*fd));
  EXPECT_EQ(ring.capacity(), offer->capacity);
  EXPECT_EQ(offer->record_size, version == 2 ? 80u : 56u);
  EXPECT_EQ(ring.format().version, static_cast<std::uint32_t>(version));
  return ring;
}

TEST(DaemonRing, TwoReadersSeeTheSocketsSamplesInOrder) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), gyro_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto a = daemon.connect();
  auto b = daemon.connect();
  auto socket_watcher = daemon.connect();
  auto ring_a = open_ring(a, 2);
  auto ring_b = open_ring(b, 1);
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
    const bool version_two = ring == &ring_a;
    SCOPED_TRACE(version_two ? "ring version 2" : "ring version 1");
    std::optional<std::uint64_t> last;
    int matched = 0;
    for (int i = 0; i < 60; ++i) {
      const auto record = ring->next(5s);
      ASSERT_TRUE(record) << daemon.log();
      if (last) {
        EXPECT_EQ(record->seq, *last + 1) << "the ring skipped or repeated a sample";
      }
      last = record->seq;
      EXPECT_EQ(record->magic,
                version_two ? protocol::kBinarySampleMagic : protocol::kBinarySampleMagicV1);
      EXPECT_EQ((record->flags & protocol::kBinaryFlagHasGyro) != 0, version_two);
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
        ASSERT_TRUE(s.gyro_rad_s && s.gyro_raw_rad_s) << "the gyro is on";
        for (int axis = 0; axis < 3; ++axis) {
          EXPECT_NEAR(record->gyro_rad_s[axis], version_two ? (*s.gyro_rad_s)[axis] : 0.0, 1e-6);
          EXPECT_NEAR(record->gyro_raw_rad_s[axis], version_two ? (*s.gyro_raw_rad_s)[axis] : 0.0,
                      1e-6);
        }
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

// The binary socket stream in both versions, next to JSON: the same samples, the gyro only in
// ACS2 (Connection::read decodes either by its magic).
TEST(DaemonRing, BinaryVersionTwoOnTheSocketCarriesTheGyro) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), gyro_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto v2 = daemon.connect();
  auto v1 = daemon.connect();
  v2.send_line("?WATCH={\"binary\":2};\n");
  v1.send_line("?WATCH={\"binary\":true};\n");
  const auto echo2 = wait_for<protocol::Watch>(v2, 5s);
  const auto echo1 = wait_for<protocol::Watch>(v1, 5s);
  ASSERT_TRUE(echo2 && echo1) << daemon.log();
  EXPECT_EQ(echo2->binary, protocol::kBinaryRecordV2);
  EXPECT_EQ(echo1->binary, protocol::kBinaryRecordV1);
  std::vector<protocol::Sample> from_v2, from_v1;
  for (int i = 0; i < 40; ++i) {
    const auto a = wait_for<protocol::Sample>(v2, 5s);
    const auto b = wait_for<protocol::Sample>(v1, 5s);
    ASSERT_TRUE(a && b) << daemon.log();
    from_v2.push_back(*a);
    from_v1.push_back(*b);
  }
  int matched = 0;
  for (const auto& a : from_v2) {
    ASSERT_TRUE(a.gyro_rad_s && a.gyro_raw_rad_s);
    // Lying still: the raw rate is the sim's zero-rate offset, within the datasheet's 20 deg/s
    // per axis (and noise).
    const double twenty_dps = 20.0 * std::numbers::pi / 180.0;
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_LT(std::abs((*a.gyro_raw_rad_s)[axis]), twenty_dps);
    for (const auto& b : from_v1) {
      if (b.seq != a.seq)
        continue;
      ++matched;
      EXPECT_FALSE(b.gyro_rad_s);
      for (int axis = 0; axis < 3; ++axis)
        EXPECT_EQ(a.acc_mps2[axis], b.acc_mps2[axis]);  // the same float, both versions
    }
  }
  EXPECT_GT(matched, 20);
}

}  // namespace
}  // namespace accelcal::test
