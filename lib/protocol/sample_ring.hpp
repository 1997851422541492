// A shared-memory ring of binary sample records for high-rate clients (like PX4's uORB or gpsd's
// SHM export): the daemon writes each sample once and does one FUTEX_WAKE, whatever the number
// of readers, who all read the same memory. The ring is a sealed memfd handed to a client over
// the socket with SCM_RIGHTS (?WATCH={"shm":true} -> SAMPLE_RING); readers can only map it
// read-only. The layout, byte by byte, is in docs/protocol.md ("The shared-memory sample ring"),
// so a C or Python client can read it without this library.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "accelcal/unique_fd.hpp"
#include "protocol/binary_sample.hpp"

namespace accelcal::protocol {

inline constexpr std::array<char, 4> kSampleRingMagic{'A', 'C', 'R', '1'};
inline constexpr std::uint32_t kSampleRingDefaultCapacity = 4096;

namespace ring_layout {

// The mapped file: one Header, then `capacity` slots. Record number n (0, 1, 2, ... in the order
// published) lives in slot n % capacity. All fields little-endian (all supported targets are).
// The header's `version` says what the slots hold: ACS2 records in 96-byte slots (version 2,
// protocol 1.6, ?WATCH={"shm":2}) or ACS1 records in 64-byte slots (version 1, "shm":true).
struct Header {
  std::array<char, 4> magic;                  // 0  "ACR1"
  std::uint32_t version;                      // 4  SlotFormat::version
  std::uint32_t header_size;                  // 8  offset of slot 0 (64)
  std::uint32_t slot_size;                    // 12 bytes per slot
  std::uint32_t record_size;                  // 16 bytes of the record in a slot
  std::uint32_t capacity;                     // 20 slots, a power of two
  std::atomic<std::uint64_t> published;       // 24 records published so far
  std::atomic<std::uint32_t> futex_word;      // 32 low 32 bits of `published`; readers FUTEX_WAIT
  std::uint32_t reserved0;                    // 36 zero
  std::atomic<std::int64_t> published_at_ns;  // 40 CLOCK_MONOTONIC of the latest publish (0: none)
  std::array<std::uint32_t, 4> reserved;      // 48 zero
};

// A slot is a seqlock: a std::atomic<std::uint64_t> `sequence` at offset 0, 2n+1 while record n
// is being written and 2n+2 once it is complete, then the record at offset 8, kept as 32-bit
// words so that reading it while it is overwritten is a relaxed atomic load (defined
// behaviour), not a data race; the sequence check then discards such a copy.
inline constexpr std::size_t kRecordOffset = 8;
struct SlotFormat {
  std::uint32_t version;
  std::uint32_t slot_size;
  std::uint32_t record_size;
};
inline constexpr SlotFormat kSlotsV2{2, 96, sizeof(BinarySample)};
inline constexpr SlotFormat kSlotsV1{1, 64, kBinarySampleV1Size};
// The format of ring version `version`; nullopt for a version this library does not know.
constexpr std::optional<SlotFormat> slot_format(std::uint32_t version) {
  if (version == kSlotsV2.version)
    return kSlotsV2;
  if (version == kSlotsV1.version)
    return kSlotsV1;
  return std::nullopt;
}
inline constexpr std::size_t kMaxRecordWords = sizeof(BinarySample) / sizeof(std::uint32_t);

static_assert(std::atomic<std::uint64_t>::is_always_lock_free &&
                  std::atomic<std::int64_t>::is_always_lock_free &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "the ring is shared between processes: its atomics must not hide a lock");
static_assert(sizeof(BinarySample) % sizeof(std::uint32_t) == 0 &&
              kBinarySampleV1Size % sizeof(std::uint32_t) == 0);
static_assert(kRecordOffset + kSlotsV2.record_size <= kSlotsV2.slot_size &&
              kRecordOffset + kSlotsV1.record_size <= kSlotsV1.slot_size &&
              kSlotsV2.slot_size % 8 == 0 && kSlotsV1.slot_size % 8 == 0);
static_assert(sizeof(Header) == 64 && offsetof(Header, published) == 24 &&
                  offsetof(Header, futex_word) == 32 && offsetof(Header, published_at_ns) == 40,
              "documented layout in docs/protocol.md");

// Bytes of the file for `capacity` slots of `format`.
constexpr std::size_t file_size(std::uint32_t capacity, const SlotFormat& format = kSlotsV2) {
  return sizeof(Header) + std::size_t{capacity} * format.slot_size;
}

}  // namespace ring_layout

// Writer side (the daemon). Creates the memfd ("accelcald-samples", MFD_CLOEXEC |
// MFD_ALLOW_SEALING), sizes and maps it read-write, then seals it (F_SEAL_SHRINK | F_SEAL_GROW |
// F_SEAL_FUTURE_WRITE | F_SEAL_SEAL) so that whoever receives the fd can only map it read-only.
// Move-only; one writer thread.
class SampleRingWriter {
 public:
  // `capacity` in records, a power of two (else accelcal::Error); `format` the slots'
  // (ring_layout::kSlotsV2 or kSlotsV1). Throws accelcal::SystemError naming the call that
  // failed.
  explicit SampleRingWriter(std::uint32_t capacity = kSampleRingDefaultCapacity,
                            const ring_layout::SlotFormat& format = ring_layout::kSlotsV2);
  SampleRingWriter(SampleRingWriter&& other) noexcept;
  SampleRingWriter& operator=(SampleRingWriter&& other) noexcept;
  SampleRingWriter(const SampleRingWriter&) = delete;
  SampleRingWriter& operator=(const SampleRingWriter&) = delete;
  ~SampleRingWriter();

  // Lock-free; no system call but one FUTEX_WAKE (readers cannot tell the writer they wait:
  // their mapping is read-only). Safe on the real-time sample path. A version-1 ring stores
  // the record's first 56 bytes as an ACS1 record (to_binary_v1).
  void publish(const BinarySample& record) noexcept;

  int fd() const noexcept { return fd_.get(); }  // to pass with SCM_RIGHTS; this keeps owning it
  std::uint32_t capacity() const noexcept { return capacity_; }
  std::size_t size_bytes() const noexcept { return ring_layout::file_size(capacity_, format_); }
  const ring_layout::SlotFormat& format() const noexcept { return format_; }
  std::uint64_t published() const noexcept { return published_; }

 private:
  UniqueFd fd_;
  void* map_ = nullptr;
  std::uint32_t capacity_ = 0;
  ring_layout::SlotFormat format_ = ring_layout::kSlotsV2;
  std::uint64_t published_ = 0;  // the writer's own copy of the header's counter
};

// Reader side (clients). Move-only; one thread per reader (any number of readers per ring).
class SampleRingReader {
 public:
  // Maps `fd` PROT_READ, MAP_SHARED and validates the header (magic, a known version, its
  // sizes, capacity, file size) and that the file is sealed against shrinking: throws
  // accelcal::Error naming the field that is wrong, accelcal::SystemError if fstat or mmap fails.
  // The fd is closed once mapped.
  explicit SampleRingReader(UniqueFd fd);
  SampleRingReader(SampleRingReader&& other) noexcept;
  SampleRingReader& operator=(SampleRingReader&& other) noexcept;
  SampleRingReader(const SampleRingReader&) = delete;
  SampleRingReader& operator=(const SampleRingReader&) = delete;
  ~SampleRingReader();

  // The next record in order, waiting at most `timeout` (FUTEX_WAIT on the header's futex word);
  // nullopt on timeout. A new reader starts with the first record published after it was made
  // (it does not replay the backlog, nor return a newest record that may be stale). If
  // the writer lapped the reader, it resumes at the oldest record still in the ring and adds the
  // records it skipped to lost(). Never returns a torn record. A version-1 ring's ACS1 record
  // comes as the ACS2 record it is the front of (magic kBinarySampleMagicV1, no gyro flag, gyro
  // fields zero).
  std::optional<BinarySample> next(std::chrono::milliseconds timeout);

  // Like next(), but this reader never waits in FUTEX_WAIT while the writer keeps its pace, so
  // the writer's FUTEX_WAKE has nobody to wake (the kernel wakes every waiter inside it, ~1 us
  // each): it learns the writer's cadence from the header's publish times, sleeps until `slack`
  // after the next publish is due and looks then. With any number of paced readers the writer's
  // cost stays that of one publish; each reader pays `slack` of latency. A writer that is late by
  // more than two periods (or stopped) is waited for with the futex, as next() does.
  std::optional<BinarySample> next_paced(
      std::chrono::milliseconds timeout,
      std::chrono::microseconds slack = std::chrono::microseconds(100));

  std::uint64_t lost() const noexcept { return lost_; }
  // Number of the record the next call to next() returns (records count from 0).
  std::uint64_t position() const noexcept { return next_; }
  std::uint32_t capacity() const noexcept { return capacity_; }
  const ring_layout::SlotFormat& format() const noexcept { return format_; }

 private:
  // Copies record n if its slot still holds it complete; nullopt if it was overwritten.
  std::optional<BinarySample> try_read(std::uint64_t n) const noexcept;
  // Record next_ (after skipping what was overwritten); nullopt if it was overwritten while
  // read. Only for published > next_.
  std::optional<BinarySample> take(std::uint64_t published) noexcept;
  // Learns the writer's publish cadence from a new `published_at_ns`.
  void observe_publish(std::int64_t at_ns) noexcept;

  const void* map_ = nullptr;
  std::size_t map_size_ = 0;
  std::uint32_t capacity_ = 0;
  ring_layout::SlotFormat format_ = ring_layout::kSlotsV2;
  std::uint64_t next_ = 0;
  std::uint64_t lost_ = 0;
  std::int64_t last_publish_ns_ = 0;  // next_paced(): the latest publish time seen
  std::int64_t cadence_ns_ = 0;       // next_paced(): the writer's publish period (0: not known)
};

}  // namespace accelcal::protocol
