// The shared-memory sample ring on a real memfd, real futexes and real threads: every record in
// order, never a torn one, losses counted exactly, a read-only reader, header validation.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "accelcal/error.hpp"
#include "protocol/sample_ring.hpp"

namespace accelcal::protocol {
namespace {

using namespace std::chrono_literals;

// FNV-1a over the record's bytes before `reserved`: a torn record (fields from two records)
// fails it.
std::uint32_t checksum(const BinarySample& r) {
  std::uint32_t hash = 2166136261u;
  const auto* bytes = reinterpret_cast<const unsigned char*>(&r);
  for (std::size_t i = 0; i < offsetof(BinarySample, reserved); ++i)
    hash = (hash ^ bytes[i]) * 16777619u;
  return hash;
}

// Every field derived from the record number, so any mix of two records is detected.
BinarySample make_record(std::uint64_t n) {
  BinarySample r;
  r.seq = n;
  r.flags = static_cast<std::uint32_t>(n * 2654435761u);
  r.t_mono_ns = static_cast<std::int64_t>(n * 1'000'003 + 17);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    r.acc_mps2[axis] = static_cast<float>((n * (axis + 3)) % 65521);
    r.raw_g[axis] = static_cast<float>(n % (axis + 7)) * 0.25f;
  }
  r.temp_c = static_cast<float>(n % 97);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    r.gyro_rad_s[axis] = static_cast<float>((n * (axis + 11)) % 8191) * 0.5f;
    r.gyro_raw_rad_s[axis] = static_cast<float>(n % (axis + 13)) * 0.125f;
  }
  r.reserved = checksum(r);
  return r;
}

bool is_intact(const BinarySample& r) {
  const BinarySample expected = make_record(r.seq);
  return r.reserved == checksum(r) && std::memcmp(&r, &expected, sizeof r) == 0;
}

UniqueFd reader_fd(const SampleRingWriter& writer) {
  return UniqueFd(::dup(writer.fd()));
}

// Waits (up to 10 s) until thread `tid` sleeps in the kernel ('S' in /proc), so a publish after
// this really has to wake it. If it never shows, the test goes on and still checks the result.
void wait_until_sleeping(pid_t tid) {
  const std::string path = "/proc/self/task/" + std::to_string(tid) + "/stat";
  for (int i = 0; i < 10000; ++i) {
    std::ifstream stat(path);
    std::string line;
    std::getline(stat, line);
    const auto close_paren = line.rfind(')');
    if (close_paren != std::string::npos && close_paren + 2 < line.size() &&
        line[close_paren + 2] == 'S')
      return;
    std::this_thread::sleep_for(1ms);
  }
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(SampleRing, CapacityMustBeAPowerOfTwo) {
  for (const std::uint32_t bad : {0u, 3u, 1000u})
    EXPECT_NE(error_of([&] { SampleRingWriter w(bad); }).find("not a power of two"),
              std::string::npos)
        << bad;
  const SampleRingWriter writer(64);
  EXPECT_EQ(writer.capacity(), 64u);
  EXPECT_EQ(writer.size_bytes(), 64u + 96u * 64u);  // version 2: 96-byte slots
  EXPECT_EQ(writer.published(), 0u);
  EXPECT_EQ(SampleRingWriter(64, ring_layout::kSlotsV1).size_bytes(), 64u + 64u * 64u);
}

// The bytes where docs/protocol.md says they are, for both versions: a C or Python reader
// that follows the document reads what the C++ reader reads.
TEST(SampleRing, BothVersionsLieWhereTheDocumentSays) {
  for (const auto& format : {ring_layout::kSlotsV2, ring_layout::kSlotsV1}) {
    SCOPED_TRACE(format.version);
    SampleRingWriter writer(8, format);
    SampleRingReader reader(reader_fd(writer));
    EXPECT_EQ(reader.format().version, format.version);
    for (std::uint64_t n = 0; n < 11; ++n)  // laps the 8 slots once
      writer.publish(make_record(n));
    std::vector<char> file(writer.size_bytes());
    ASSERT_EQ(::pread(writer.fd(), file.data(), file.size(), 0), static_cast<ssize_t>(file.size()));
    std::uint32_t header[5];
    std::memcpy(header, file.data() + 4, sizeof header);
    EXPECT_EQ(header[0], format.version);
    EXPECT_EQ(header[1], 64u);
    EXPECT_EQ(header[2], format.version == 2 ? 96u : 64u);
    EXPECT_EQ(header[3], format.version == 2 ? 80u : 56u);
    EXPECT_EQ(header[4], 8u);
    const std::uint64_t n = 4;  // in slot 4; make_record(4)'s flags have bit 2 (gyro) set
    ASSERT_NE(make_record(n).flags & kBinaryFlagHasGyro, 0u);
    const char* slot = file.data() + 64 + header[2] * (n % 8);
    std::uint64_t sequence = 0;
    std::memcpy(&sequence, slot, 8);
    EXPECT_EQ(sequence, 2 * n + 2);
    EXPECT_EQ(std::string(slot + 8, 4), format.version == 2 ? "ACS2" : "ACS1");
    const auto decoded =
        from_binary(std::as_bytes(std::span(slot + 8, static_cast<std::size_t>(header[3]))));
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->seq, n);
    ASSERT_EQ(decoded->gyro_rad_s.has_value(), format.version == 2);  // ACS1 drops the flag
    if (decoded->gyro_rad_s) {
      EXPECT_FLOAT_EQ(static_cast<float>((*decoded->gyro_rad_s)[1]), make_record(n).gyro_rad_s[1]);
    }
    // The reader gives the records in order; a version-1 ring's without the gyro fields.
    const auto first = reader.next(0ms);
    ASSERT_TRUE(first);
    EXPECT_EQ(reader.lost(), 3u);  // 0..2 were overwritten: it resumes at 3
    EXPECT_EQ(first->seq, 3u);
    if (format.version == 2) {
      EXPECT_TRUE(is_intact(*first));
    } else {
      EXPECT_EQ(first->magic, kBinarySampleMagicV1);
      EXPECT_EQ(first->gyro_rad_s, (std::array<float, 3>{}));
      EXPECT_EQ(first->acc_mps2, make_record(3).acc_mps2);
    }
  }
}

TEST(SampleRing, ConcurrentReadersSeeEveryRecordInOrderWithNoTornRecord) {
  constexpr std::uint64_t kRecords = 100'000;
  constexpr int kReaders = 4;
  SampleRingWriter writer(1u << 17);  // room for all: no reader can be lapped
  std::vector<SampleRingReader> readers;
  for (int i = 0; i < kReaders; ++i)
    readers.emplace_back(reader_fd(writer));  // each its own read-only mapping
  std::vector<std::uint64_t> in_order(kReaders, 0), intact(kReaders, 0), lost(kReaders, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReaders; ++i) {
    threads.emplace_back([&, i] {
      for (std::uint64_t n = 0; n < kRecords; ++n) {
        const auto record = readers[i].next(10s);
        if (!record)
          break;
        in_order[i] += record->seq == n ? 1 : 0;
        intact[i] += is_intact(*record) ? 1 : 0;
      }
      lost[i] = readers[i].lost();
    });
  }
  for (std::uint64_t n = 0; n < kRecords; ++n)
    writer.publish(make_record(n));  // full speed, no pacing
  for (auto& t : threads)
    t.join();
  EXPECT_EQ(writer.published(), kRecords);
  for (int i = 0; i < kReaders; ++i) {
    EXPECT_EQ(in_order[i], kRecords) << "reader " << i;
    EXPECT_EQ(intact[i], kRecords) << "reader " << i;
    EXPECT_EQ(lost[i], 0u) << "reader " << i;
  }
}

// A ring of 8 slots written at full speed: readers are lapped over and over and read slots
// while they are overwritten. Nothing torn may come out, and each record number is either
// returned or counted as lost, exactly once.
TEST(SampleRing, TinyRingUnderFullSpeedNeverTearsAndAccountsForEveryRecord) {
  constexpr std::uint64_t kRecords = 200'000;
  constexpr int kReaders = 2;
  SampleRingWriter writer(8);
  std::vector<SampleRingReader> readers;
  for (int i = 0; i < kReaders; ++i)
    readers.emplace_back(reader_fd(writer));
  std::vector<std::uint64_t> returned(kReaders, 0), torn(kReaders, 0), out_of_order(kReaders, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReaders; ++i) {
    threads.emplace_back([&, i] {
      SampleRingReader& reader = readers[i];
      std::uint64_t last = 0;
      bool first = true;
      while (reader.position() < kRecords) {
        const auto record = reader.next(10s);
        if (!record)
          break;
        ++returned[i];
        torn[i] += is_intact(*record) ? 0 : 1;
        // The record is the one the reader says it just read, after the ones before it.
        out_of_order[i] +=
            (record->seq + 1 != reader.position() || (!first && record->seq <= last)) ? 1 : 0;
        last = record->seq;
        first = false;
      }
    });
  }
  for (std::uint64_t n = 0; n < kRecords; ++n)
    writer.publish(make_record(n));
  for (auto& t : threads)
    t.join();
  for (int i = 0; i < kReaders; ++i) {
    EXPECT_EQ(torn[i], 0u) << "reader " << i;
    EXPECT_EQ(out_of_order[i], 0u) << "reader " << i;
    EXPECT_EQ(returned[i] + readers[i].lost(), kRecords) << "reader " << i;
    EXPECT_EQ(readers[i].position(), kRecords) << "reader " << i;
  }
}

TEST(SampleRing, LappedReaderSkipsToTheOldestRecordAndCountsTheLossExactly) {
  constexpr std::uint32_t kCapacity = 16;
  constexpr std::uint64_t kRecords = 3 * kCapacity + 5;
  SampleRingWriter writer(kCapacity);
  SampleRingReader reader(reader_fd(writer));  // created on the empty ring: starts at record 0
  for (std::uint64_t n = 0; n < kRecords; ++n)
    writer.publish(make_record(n));
  std::vector<std::uint64_t> seen;
  while (auto record = reader.next(0ms)) {
    ASSERT_TRUE(is_intact(*record));
    seen.push_back(record->seq);
  }
  ASSERT_EQ(seen.size(), kCapacity);
  EXPECT_EQ(seen.front(), kRecords - kCapacity);
  EXPECT_EQ(seen.back(), kRecords - 1);
  EXPECT_EQ(reader.lost(), kRecords - kCapacity);
  // Reading on after the catch-up loses nothing more.
  writer.publish(make_record(kRecords));
  const auto more = reader.next(1s);
  ASSERT_TRUE(more);
  EXPECT_EQ(more->seq, kRecords);
  EXPECT_EQ(reader.lost(), kRecords - kCapacity);
}

TEST(SampleRing, NewReaderStartsWithTheNextRecordNotTheBacklog) {
  SampleRingWriter writer(32);
  for (std::uint64_t n = 0; n < 20; ++n)
    writer.publish(make_record(n));
  SampleRingReader reader(reader_fd(writer));
  EXPECT_EQ(reader.position(), 20u);
  EXPECT_FALSE(reader.next(0ms)) << "nothing from before the reader came";
  writer.publish(make_record(20));
  const auto first = reader.next(0ms);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->seq, 20u);
  EXPECT_EQ(reader.lost(), 0u);
}

TEST(SampleRing, TimeoutReturnsNothing) {
  SampleRingWriter writer(16);
  SampleRingReader reader(reader_fd(writer));
  EXPECT_FALSE(reader.next(20ms));
  writer.publish(make_record(0));
  ASSERT_TRUE(reader.next(20ms));
  EXPECT_FALSE(reader.next(20ms));  // nothing new since
  EXPECT_EQ(reader.position(), 1u);
}

TEST(SampleRing, ReaderBlockedInNextIsWokenByOnePublish) {
  SampleRingWriter writer(16);
  SampleRingReader reader(reader_fd(writer));
  std::atomic<pid_t> tid{0};
  // The reader's timeout is far longer than the wait below: a missed wake-up shows as no record.
  auto result = std::async(std::launch::async, [&] {
    tid = static_cast<pid_t>(::syscall(SYS_gettid));
    return reader.next(120s);
  });
  while (tid == 0)
    std::this_thread::yield();
  wait_until_sleeping(tid);
  writer.publish(make_record(42));
  ASSERT_EQ(result.wait_for(60s), std::future_status::ready) << "the reader was not woken";
  const auto record = result.get();
  ASSERT_TRUE(record);
  EXPECT_EQ(record->seq, 42u);
  EXPECT_TRUE(is_intact(*record));
}

// FUTEX_WAIT on the futex word of a read-only mapping: it must sleep (ETIMEDOUT), not fail with
// EFAULT, and one publish from the writer's mapping (a shared futex) must wake it.
TEST(SampleRing, FutexWaitWorksOnAReadOnlyMapping) {
  SampleRingWriter writer(16);
  void* map = ::mmap(nullptr, writer.size_bytes(), PROT_READ, MAP_SHARED, writer.fd(), 0);
  ASSERT_NE(map, MAP_FAILED);
  const auto* word = reinterpret_cast<const std::uint32_t*>(
      static_cast<const char*>(map) + offsetof(ring_layout::Header, futex_word));
  auto wait = [&](std::uint32_t expected, long timeout_ms) {
    timespec t{timeout_ms / 1000, (timeout_ms % 1000) * 1'000'000};
    const long rc = ::syscall(SYS_futex, word, FUTEX_WAIT, expected, &t, nullptr, 0);
    return rc == 0 ? 0 : errno;
  };
  EXPECT_EQ(wait(0, 20), ETIMEDOUT);
  EXPECT_EQ(wait(7, 20), EAGAIN);  // the word is 0, not 7
  std::atomic<pid_t> tid{0};
  auto woken = std::async(std::launch::async, [&] {
    tid = static_cast<pid_t>(::syscall(SYS_gettid));
    return wait(0, 120'000);
  });
  while (tid == 0)
    std::this_thread::yield();
  wait_until_sleeping(tid);
  writer.publish(make_record(0));
  EXPECT_EQ(woken.get(), 0) << "0: woken by the writer's FUTEX_WAKE";
  EXPECT_EQ(*word, 1u);
  ::munmap(map, writer.size_bytes());
}

TEST(SampleRing, ReceiverCannotWriteResizeOrUnsealTheRing) {
  SampleRingWriter writer(16);
  const int fd = writer.fd();
  const int seals = ::fcntl(fd, F_GET_SEALS);
  EXPECT_EQ(seals, F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_FUTURE_WRITE | F_SEAL_SEAL);
  errno = 0;
  EXPECT_EQ(::mmap(nullptr, writer.size_bytes(), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0),
            MAP_FAILED);
  EXPECT_EQ(errno, EPERM);
  errno = 0;
  EXPECT_NE(::ftruncate(fd, static_cast<off_t>(writer.size_bytes() * 2)), 0);
  EXPECT_EQ(errno, EPERM);
  errno = 0;
  EXPECT_NE(::ftruncate(fd, 8), 0);
  EXPECT_EQ(errno, EPERM);
  const char zero = 0;
  errno = 0;
  EXPECT_LT(::pwrite(fd, &zero, 1, 0), 0);
  EXPECT_EQ(errno, EPERM);
  errno = 0;
  EXPECT_NE(::fcntl(fd, F_ADD_SEALS, F_SEAL_WRITE), 0);  // F_SEAL_SEAL: no more changes
  EXPECT_EQ(errno, EPERM);
  // A read-only mapping cannot be made writable later either.
  void* map = ::mmap(nullptr, writer.size_bytes(), PROT_READ, MAP_SHARED, fd, 0);
  ASSERT_NE(map, MAP_FAILED);
  errno = 0;
  EXPECT_NE(::mprotect(map, writer.size_bytes(), PROT_READ | PROT_WRITE), 0);
  EXPECT_EQ(errno, EACCES);
  ::munmap(map, writer.size_bytes());
}

// A copy of a real ring's file, changed by `edit`, in a new memfd of `size` bytes (sealed
// against resizing unless `seal` is false).
UniqueFd edited_ring(std::size_t size, const std::function<void(std::vector<char>&)>& edit,
                     bool seal = true) {
  const SampleRingWriter writer(16);
  std::vector<char> bytes(writer.size_bytes());
  EXPECT_EQ(::pread(writer.fd(), bytes.data(), bytes.size(), 0),
            static_cast<ssize_t>(bytes.size()));
  edit(bytes);
  bytes.resize(size);
  UniqueFd fd(::memfd_create("bad-ring", MFD_CLOEXEC | MFD_ALLOW_SEALING));
  EXPECT_EQ(::write(fd.get(), bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  if (seal) {
    EXPECT_EQ(::fcntl(fd.get(), F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW), 0);
  }
  return fd;
}

template <typename T>
void put(std::vector<char>& bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

TEST(SampleRing, BadHeaderIsRefusedNamingTheField) {
  const std::size_t full = ring_layout::file_size(16);
  auto refusal = [](UniqueFd fd) {
    return error_of([&] { SampleRingReader reader(std::move(fd)); });
  };
  EXPECT_EQ(refusal(edited_ring(full, [](auto&) {})), "no error");  // the unedited copy is fine
  EXPECT_NE(refusal(edited_ring(full, [](auto& b) { b[3] = '9'; })).find("field 'magic'"),
            std::string::npos);
  EXPECT_NE(refusal(edited_ring(full, [](auto& b) { put<std::uint32_t>(b, 4, 3); }))
                .find("field 'version': is 3, expected 2 or 1"),
            std::string::npos);
  EXPECT_NE(refusal(edited_ring(full, [](auto& b) { put<std::uint32_t>(b, 16, 48); }))
                .find("field 'record_size': is 48, expected 80"),
            std::string::npos);
  EXPECT_NE(refusal(edited_ring(full, [](auto& b) { put<std::uint32_t>(b, 20, 12); }))
                .find("field 'capacity'"),
            std::string::npos);
  // Capacity 32 in a file made for 16: the slots past the end are not there.
  EXPECT_NE(
      refusal(edited_ring(full, [](auto& b) { put<std::uint32_t>(b, 20, 32); })).find("file size"),
      std::string::npos);
  EXPECT_NE(refusal(edited_ring(full - 96, [](auto&) {})).find("file size"), std::string::npos);
  // A version-1 header over version-2 slots: the slot size is what it names.
  EXPECT_NE(refusal(edited_ring(full, [](auto& b) { put<std::uint32_t>(b, 4, 1); }))
                .find("field 'slot_size': is 96, expected 64"),
            std::string::npos);
  EXPECT_NE(refusal(edited_ring(20, [](auto&) {})).find("file size"), std::string::npos);
  // Intact, but it could shrink under the reader's mapping (SIGBUS): refused.
  EXPECT_NE(refusal(edited_ring(
                        full, [](auto&) {}, false))
                .find("F_SEAL_SHRINK"),
            std::string::npos);
}

}  // namespace
}  // namespace accelcal::protocol
