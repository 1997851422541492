// Connection over a real socketpair: JSON lines and binary sample records interleaved, split at
// awkward places, come out in order from read() (decoded) and read_raw() (lines verbatim).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <string>
#include <variant>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "protocol/binary_sample.hpp"
#include "protocol/codec.hpp"
#include "protocol/connection.hpp"

namespace accelcal::protocol {
namespace {

using namespace std::chrono_literals;

struct Pair {
  Connection client;
  UniqueFd daemon;
};

Pair connected_pair() {
  std::array<int, 2> fds{};
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds.data()) != 0)
    throw SystemError("socketpair", "failed", errno);
  return {Connection::adopt(UniqueFd(fds[0]), "test"), UniqueFd(fds[1])};
}

void write_all(int fd, const std::string& bytes) {
  ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

// An ACS2 record (with a gyro reading), or the ACS1 record of the same sample.
std::string record_bytes(std::uint64_t seq, float x, bool version_one = false) {
  Sample s;
  s.seq = seq;
  s.t_mono_ns = static_cast<std::int64_t>(seq) * 1'000'000;
  s.acc_mps2 = {x, 0.0, 9.8};
  s.gyro_rad_s = Vector3{0.0, 0.0, x};
  s.calibrated = true;
  const BinarySample record = to_binary(s, {0.1, 0.0, 1.0}, {0.0, 0.0, x});
  if (version_one) {
    const auto v1 = to_binary_v1(record);
    return std::string(reinterpret_cast<const char*>(v1.data()), v1.size());
  }
  std::string out(sizeof record, '\0');
  std::memcpy(out.data(), &record, sizeof record);
  return out;
}

// A STATUS line as this build's daemon writes it.
const std::string kStatusLine = [] {
  Status s;
  s.state = "streaming";
  s.sensor = "ok";
  s.sensor_kind = "sim";
  s.rate_hz = 100.0;
  s.samples = 5;
  s.clients = 1;
  std::string line = encode(s);
  if (!line.empty() && line.back() == '\n')
    line.pop_back();
  return line;
}();

TEST(ConnectionRead, RawGivesRecordsDecodedAndLinesVerbatimInOrder) {
  auto [client, daemon] = connected_pair();
  const std::string stream = record_bytes(1, 0.5f) + kStatusLine + "\n" + record_bytes(2, -0.25f) +
                             "{\"class\":\"NEW\"}\n";
  // Split inside the first record and inside the line: the reader must keep partial input.
  write_all(daemon.get(), stream.substr(0, 30));
  EXPECT_FALSE(client.read_raw(20ms).has_value());
  write_all(daemon.get(), stream.substr(30, 60));
  auto first = client.read_raw(200ms);
  ASSERT_TRUE(first && std::holds_alternative<Sample>(*first));
  EXPECT_EQ(std::get<Sample>(*first).seq, 1u);
  EXPECT_FLOAT_EQ(static_cast<float>(std::get<Sample>(*first).acc_mps2[0]), 0.5f);
  EXPECT_TRUE(std::get<Sample>(*first).calibrated);
  write_all(daemon.get(), stream.substr(90));
  auto second = client.read_raw(200ms);
  ASSERT_TRUE(second && std::holds_alternative<std::string>(*second));
  EXPECT_EQ(std::get<std::string>(*second), kStatusLine);
  auto third = client.read_raw(200ms);
  ASSERT_TRUE(third && std::holds_alternative<Sample>(*third));
  EXPECT_EQ(std::get<Sample>(*third).seq, 2u);
  // An object this build does not know is still handed over as text by read_raw...
  auto fourth = client.read_raw(200ms);
  ASSERT_TRUE(fourth && std::holds_alternative<std::string>(*fourth));
  EXPECT_EQ(std::get<std::string>(*fourth), "{\"class\":\"NEW\"}");
  EXPECT_FALSE(client.read_raw(10ms).has_value());
}

TEST(ConnectionRead, ReadDecodesTheSameStreamAndNamesAMalformedLine) {
  auto [client, daemon] = connected_pair();
  write_all(daemon.get(), record_bytes(7, 1.0f) + kStatusLine + "\n{\"class\":\"NEW\"}\n");
  auto sample = client.read(200ms);
  ASSERT_TRUE(sample && std::holds_alternative<Sample>(*sample));
  EXPECT_EQ(std::get<Sample>(*sample).seq, 7u);
  auto status = client.read(200ms);
  ASSERT_TRUE(status && std::holds_alternative<Status>(*status));
  EXPECT_EQ(std::get<Status>(*status).samples, 5u);
  // ...while read() refuses it with the connection's name.
  try {
    (void)client.read(200ms);
    FAIL() << "an unknown class was decoded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed line from accelcald"), std::string::npos)
        << e.what();
  }
}

// A relay may see both versions (records of a 1.5 daemon, then of a 1.6 one): each is cut at
// its own length, even when the magic itself arrives in pieces.
TEST(ConnectionRead, RecordsOfBothVersionsAreCutAtTheirOwnLength) {
  auto [client, daemon] = connected_pair();
  const std::string stream = record_bytes(1, 0.5f, true) + record_bytes(2, -0.25f) + kStatusLine +
                             "\n" + record_bytes(3, 2.0f, true);
  write_all(daemon.get(), stream.substr(0, 58));  // the ACS1 record and 2 bytes of the next magic
  auto first = client.read_raw(200ms);
  ASSERT_TRUE(first && std::holds_alternative<Sample>(*first));
  EXPECT_EQ(std::get<Sample>(*first).seq, 1u);
  EXPECT_FALSE(std::get<Sample>(*first).gyro_rad_s);
  EXPECT_FALSE(client.read_raw(20ms).has_value());
  write_all(daemon.get(), stream.substr(58));
  auto second = client.read(200ms);
  ASSERT_TRUE(second && std::holds_alternative<Sample>(*second));
  EXPECT_EQ(std::get<Sample>(*second).seq, 2u);
  ASSERT_TRUE(std::get<Sample>(*second).gyro_rad_s);
  EXPECT_FLOAT_EQ(static_cast<float>((*std::get<Sample>(*second).gyro_rad_s)[2]), -0.25f);
  auto status = client.read(200ms);
  ASSERT_TRUE(status && std::holds_alternative<Status>(*status));
  auto third = client.read(200ms);
  ASSERT_TRUE(third && std::holds_alternative<Sample>(*third));
  EXPECT_EQ(std::get<Sample>(*third).seq, 3u);
  EXPECT_FALSE(client.read(10ms).has_value());
}

TEST(ConnectionRead, CorruptRecordAndClosedSocketAreErrors) {
  auto [client, daemon] = connected_pair();
  std::string bad = record_bytes(1, 0.0f);
  bad[1] = 'X';  // 'A' still announces a record; the rest of the magic is wrong
  write_all(daemon.get(), bad);
  EXPECT_THROW((void)client.read_raw(200ms), Error);
  daemon.reset();
  EXPECT_THROW((void)client.read_raw(200ms), Error);
}

}  // namespace
}  // namespace accelcal::protocol
