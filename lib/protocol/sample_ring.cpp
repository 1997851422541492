#include "protocol/sample_ring.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <climits>
#include <cstring>
#include <ctime>
#include <new>
#include <string>
#include <utility>

#include "accelcal/error.hpp"

namespace accelcal::protocol {

namespace {

using ring_layout::Header;
using ring_layout::kMaxRecordWords;
using ring_layout::kRecordOffset;
using ring_layout::SlotFormat;

constexpr const char* kMemfdName = "accelcald-samples";

Header& header_of(void* map) {
  return *static_cast<Header*>(map);
}
const Header& header_of(const void* map) {
  return *static_cast<const Header*>(map);
}
// Slot n % capacity of the mapping: its sequence at offset 0, its record's words at offset 8
// (ring_layout), objects the writer constructed in place.
std::byte* slot_of(void* map, std::uint64_t n, std::uint32_t capacity, const SlotFormat& format) {
  return static_cast<std::byte*>(map) + sizeof(Header) + (n & (capacity - 1)) * format.slot_size;
}
const std::byte* slot_of(const void* map, std::uint64_t n, std::uint32_t capacity,
                         const SlotFormat& format) {
  return static_cast<const std::byte*>(map) + sizeof(Header) +
         (n & (capacity - 1)) * format.slot_size;
}
std::atomic<std::uint64_t>& sequence_of(std::byte* slot) {
  return *std::launder(reinterpret_cast<std::atomic<std::uint64_t>*>(slot));
}
const std::atomic<std::uint64_t>& sequence_of(const std::byte* slot) {
  return *std::launder(reinterpret_cast<const std::atomic<std::uint64_t>*>(slot));
}
std::atomic<std::uint32_t>& word_of(std::byte* slot, std::size_t i) {
  return *std::launder(reinterpret_cast<std::atomic<std::uint32_t>*>(slot + kRecordOffset + 4 * i));
}
const std::atomic<std::uint32_t>& word_of(const std::byte* slot, std::size_t i) {
  return *std::launder(
      reinterpret_cast<const std::atomic<std::uint32_t>*>(slot + kRecordOffset + 4 * i));
}

// The kernel reads the word itself; std::atomic<std::uint32_t> is a plain 32-bit word in memory
// (lock-free, asserted in the header).
std::uint32_t* futex_address(const std::atomic<std::uint32_t>& word) {
  return reinterpret_cast<std::uint32_t*>(const_cast<std::atomic<std::uint32_t>*>(&word));
}

// Shared futex (no FUTEX_PRIVATE_FLAG): the waiters are in other processes.
void futex_wake_all(const std::atomic<std::uint32_t>& word) noexcept {
  ::syscall(SYS_futex, futex_address(word), FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0);
}

// Sleeps while the word still equals `expected`, at most `timeout`. Early returns (EAGAIN,
// EINTR) are fine: the caller re-checks. FUTEX_WAIT only reads the word, so it works on a
// read-only mapping.
std::int64_t monotonic_ns() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

void futex_wait(const std::atomic<std::uint32_t>& word, std::uint32_t expected,
                std::chrono::nanoseconds timeout) noexcept {
  const auto ns = timeout.count();
  timespec relative{};
  relative.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  relative.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  ::syscall(SYS_futex, futex_address(word), FUTEX_WAIT, expected, &relative, nullptr, 0);
}

bool is_power_of_two(std::uint32_t n) {
  return n != 0 && (n & (n - 1)) == 0;
}

std::string printable(const std::array<char, 4>& magic) {
  std::string text;
  for (const char c : magic) {
    if (c >= 0x20 && c < 0x7f)
      text += c;
    else
      text += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
  }
  return text;
}

void check_field(const char* field, std::uint32_t value, std::uint32_t expected) {
  if (value != expected)
    throw Error(fmt::format("sample ring header field '{}'", field),
                fmt::format("is {}, expected {}", value, expected));
}

}  // namespace

// --- writer ---------------------------------------------------------------------------------

SampleRingWriter::SampleRingWriter(std::uint32_t capacity, const SlotFormat& format)
    : capacity_(capacity), format_(format) {
  if (!is_power_of_two(capacity))
    throw Error("sample ring capacity", fmt::format("{} is not a power of two", capacity));
  if (const auto known = ring_layout::slot_format(format.version);
      !known || known->slot_size != format.slot_size || known->record_size != format.record_size)
    throw Error("sample ring format",
                fmt::format("version {} is not a known slot layout", format.version));
  fd_.reset(::memfd_create(kMemfdName, MFD_CLOEXEC | MFD_ALLOW_SEALING));
  if (!fd_)
    throw SystemError("sample ring", "memfd_create failed", errno);
  const std::size_t bytes = size_bytes();
  if (::ftruncate(fd_.get(), static_cast<off_t>(bytes)) != 0)
    throw SystemError("sample ring", fmt::format("ftruncate to {} bytes failed", bytes), errno);
  void* map = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), 0);
  if (map == MAP_FAILED)
    throw SystemError("sample ring", fmt::format("mmap of {} bytes failed", bytes), errno);
  map_ = map;
  // The file is zero-filled: construct the objects in it (value-initialised: all zero).
  Header& header = *new (map) Header{};
  header.magic = kSampleRingMagic;
  header.version = format.version;
  header.header_size = sizeof(Header);
  header.slot_size = format.slot_size;
  header.record_size = format.record_size;
  header.capacity = capacity;
  for (std::uint32_t i = 0; i < capacity; ++i) {
    std::byte* slot = slot_of(map, i, capacity, format);
    new (slot) std::atomic<std::uint64_t>(0);
    for (std::size_t w = 0; w < format.record_size / 4; ++w)
      new (slot + kRecordOffset + 4 * w) std::atomic<std::uint32_t>(0);
  }
  // Sealed after our own writable mapping exists: F_SEAL_FUTURE_WRITE leaves it writable but
  // refuses every later writable mapping, write() and mprotect(PROT_WRITE) on this file.
  if (::fcntl(fd_.get(), F_ADD_SEALS,
              F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_FUTURE_WRITE | F_SEAL_SEAL) != 0) {
    const int err = errno;
    ::munmap(map_, bytes);
    map_ = nullptr;
    throw SystemError("sample ring", "fcntl(F_ADD_SEALS) failed", err);
  }
}

SampleRingWriter::SampleRingWriter(SampleRingWriter&& other) noexcept
    : fd_(std::move(other.fd_)),
      map_(std::exchange(other.map_, nullptr)),
      capacity_(other.capacity_),
      format_(other.format_),
      published_(other.published_) {}

SampleRingWriter& SampleRingWriter::operator=(SampleRingWriter&& other) noexcept {
  if (this != &other) {
    if (map_ != nullptr)
      ::munmap(map_, size_bytes());
    fd_ = std::move(other.fd_);
    map_ = std::exchange(other.map_, nullptr);
    capacity_ = other.capacity_;
    format_ = other.format_;
    published_ = other.published_;
  }
  return *this;
}

SampleRingWriter::~SampleRingWriter() {
  if (map_ != nullptr)
    ::munmap(map_, size_bytes());
}

void SampleRingWriter::publish(const BinarySample& record) noexcept {
  auto words = std::bit_cast<std::array<std::uint32_t, kMaxRecordWords>>(record);
  if (format_.record_size != sizeof(BinarySample)) {
    const auto v1 = to_binary_v1(record);
    std::memcpy(words.data(), v1.data(), v1.size());
  }
  const std::size_t count = format_.record_size / 4;
  const std::uint64_t n = published_;
  std::byte* slot = slot_of(map_, n, capacity_, format_);
  std::atomic<std::uint64_t>& sequence = sequence_of(slot);
  // Seqlock write: odd while writing; the release fence keeps the record's stores after it.
  sequence.store(2 * n + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  for (std::size_t i = 0; i < count; ++i)
    word_of(slot, i).store(words[i], std::memory_order_relaxed);
  sequence.store(2 * n + 2, std::memory_order_release);
  published_ = n + 1;
  Header& header = header_of(map_);
  header.published_at_ns.store(monotonic_ns(), std::memory_order_relaxed);  // vDSO: no syscall
  header.published.store(published_, std::memory_order_release);
  header.futex_word.store(static_cast<std::uint32_t>(published_), std::memory_order_release);
  futex_wake_all(header.futex_word);
}

// --- reader ---------------------------------------------------------------------------------

SampleRingReader::SampleRingReader(UniqueFd fd) {
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw SystemError("sample ring fd " + std::to_string(fd.get()), "fstat failed", errno);
  const auto file_bytes = static_cast<std::size_t>(st.st_size);
  if (st.st_size < static_cast<off_t>(sizeof(Header)))
    throw Error("sample ring file size", fmt::format("{} bytes is smaller than the {}-byte header",
                                                     st.st_size, sizeof(Header)));
  // A file that can shrink under the mapping would crash this process (SIGBUS) on the next
  // read: only a ring sealed against that is trusted.
  const int seals = ::fcntl(fd.get(), F_GET_SEALS);
  if (seals < 0 || (seals & F_SEAL_SHRINK) == 0)
    throw Error("sample ring seals", "the file is not sealed against shrinking (F_SEAL_SHRINK)");
  void* map = ::mmap(nullptr, file_bytes, PROT_READ, MAP_SHARED, fd.get(), 0);
  if (map == MAP_FAILED)
    throw SystemError("sample ring", fmt::format("mmap of {} bytes failed", file_bytes), errno);
  map_ = map;
  map_size_ = file_bytes;
  try {
    const Header& header = header_of(map_);
    if (header.magic != kSampleRingMagic)
      throw Error("sample ring header field 'magic'",
                  fmt::format("is \"{}\", expected \"{}\"", printable(header.magic),
                              printable(kSampleRingMagic)));
    const auto format = ring_layout::slot_format(header.version);
    if (!format)
      throw Error(
          "sample ring header field 'version'",
          fmt::format("is {}, expected {} or {} (a newer daemon than this reader?)", header.version,
                      ring_layout::kSlotsV2.version, ring_layout::kSlotsV1.version));
    check_field("header_size", header.header_size, sizeof(Header));
    check_field("slot_size", header.slot_size, format->slot_size);
    check_field("record_size", header.record_size, format->record_size);
    if (!is_power_of_two(header.capacity))
      throw Error("sample ring header field 'capacity'",
                  fmt::format("{} is not a power of two", header.capacity));
    const std::size_t needed = ring_layout::file_size(header.capacity, *format);
    if (file_bytes < needed)
      throw Error("sample ring file size", fmt::format("{} bytes, but capacity {} needs {}",
                                                       file_bytes, header.capacity, needed));
    capacity_ = header.capacity;
    format_ = *format;
  } catch (...) {
    ::munmap(map, map_size_);
    map_ = nullptr;
    throw;
  }
  // The next record written is the first this reader gets: none from before it came (the
  // newest one may be old if the writer paused), as a socket WATCH starts with the next sample.
  next_ = header_of(map_).published.load(std::memory_order_acquire);
}

SampleRingReader::SampleRingReader(SampleRingReader&& other) noexcept
    : map_(std::exchange(other.map_, nullptr)),
      map_size_(other.map_size_),
      capacity_(other.capacity_),
      format_(other.format_),
      next_(other.next_),
      lost_(other.lost_),
      last_publish_ns_(other.last_publish_ns_),
      cadence_ns_(other.cadence_ns_) {}

SampleRingReader& SampleRingReader::operator=(SampleRingReader&& other) noexcept {
  if (this != &other) {
    if (map_ != nullptr)
      ::munmap(const_cast<void*>(map_), map_size_);
    map_ = std::exchange(other.map_, nullptr);
    map_size_ = other.map_size_;
    capacity_ = other.capacity_;
    format_ = other.format_;
    next_ = other.next_;
    lost_ = other.lost_;
    last_publish_ns_ = other.last_publish_ns_;
    cadence_ns_ = other.cadence_ns_;
  }
  return *this;
}

SampleRingReader::~SampleRingReader() {
  if (map_ != nullptr)
    ::munmap(const_cast<void*>(map_), map_size_);
}

std::optional<BinarySample> SampleRingReader::try_read(std::uint64_t n) const noexcept {
  const std::byte* slot = slot_of(map_, n, capacity_, format_);
  const std::atomic<std::uint64_t>& sequence = sequence_of(slot);
  const std::uint64_t complete = 2 * n + 2;
  // Seqlock read: the acquire load orders the copy after it, the acquire fence orders the copy
  // before the second load; the same even sequence before and after means nothing overwrote it.
  if (sequence.load(std::memory_order_acquire) != complete)
    return std::nullopt;
  std::array<std::uint32_t, kMaxRecordWords> words{};  // an ACS1 record leaves the gyro zero
  for (std::size_t i = 0; i < format_.record_size / 4; ++i)
    words[i] = word_of(slot, i).load(std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_acquire);
  if (sequence.load(std::memory_order_relaxed) != complete)
    return std::nullopt;
  return std::bit_cast<BinarySample>(words);
}

std::optional<BinarySample> SampleRingReader::take(std::uint64_t published) noexcept {
  // Records before published - capacity are certainly overwritten; skip them unread.
  const std::uint64_t oldest = published > capacity_ ? published - capacity_ : 0;
  if (next_ < oldest) {
    lost_ += oldest - next_;
    next_ = oldest;
  }
  if (auto record = try_read(next_)) {
    ++next_;
    return record;
  }
  // Overwritten while we looked (the writer is a lap ahead): count it and go on; the caller
  // reloads `published` and skips to the new oldest record.
  lost_ += 1;
  ++next_;
  return std::nullopt;
}

std::optional<BinarySample> SampleRingReader::next(std::chrono::milliseconds timeout) {
  const Header& header = header_of(map_);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // Loaded before `published`: the writer stores it after, so a wake-up between the two
    // loads makes FUTEX_WAIT return at once instead of being missed.
    const std::uint32_t word = header.futex_word.load(std::memory_order_acquire);
    const std::uint64_t published = header.published.load(std::memory_order_acquire);
    if (published > next_) {
      if (auto record = take(published))
        return record;
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline)
      return std::nullopt;
    futex_wait(header.futex_word, word, deadline - now);
  }
}

void SampleRingReader::observe_publish(std::int64_t at_ns) noexcept {
  if (at_ns == last_publish_ns_)
    return;
  const std::int64_t interval = at_ns - last_publish_ns_;
  const bool first = last_publish_ns_ == 0;
  last_publish_ns_ = at_ns;
  // Publishes of one batch (a FIFO read of several samples) are microseconds apart: not the
  // cadence. A reader that slept through a publish sees twice the period: not either.
  constexpr std::int64_t kShortestCadenceNs = 100'000;
  if (first || interval < kShortestCadenceNs)
    return;
  if (cadence_ns_ == 0 || interval < cadence_ns_ * 3 / 2)
    cadence_ns_ = cadence_ns_ == 0 ? interval : (7 * cadence_ns_ + interval) / 8;
}

std::optional<BinarySample> SampleRingReader::next_paced(std::chrono::milliseconds timeout,
                                                         std::chrono::microseconds slack) {
  using std::chrono::nanoseconds;
  const Header& header = header_of(map_);
  const std::int64_t deadline_ns = monotonic_ns() + nanoseconds(timeout).count();
  const std::int64_t slack_ns = nanoseconds(slack).count();
  for (;;) {
    const std::uint32_t word = header.futex_word.load(std::memory_order_acquire);
    const std::uint64_t published = header.published.load(std::memory_order_acquire);
    observe_publish(header.published_at_ns.load(std::memory_order_relaxed));
    if (published > next_) {
      if (auto record = take(published))
        return record;
      continue;
    }
    const std::int64_t now = monotonic_ns();
    if (now >= deadline_ns)
      return std::nullopt;
    const std::int64_t due = last_publish_ns_ + cadence_ns_ + slack_ns;
    if (cadence_ns_ == 0 || last_publish_ns_ == 0 || now > last_publish_ns_ + 2 * cadence_ns_) {
      // Cadence not known yet, or the writer is late or stopped: let it wake us.
      futex_wait(header.futex_word, word, nanoseconds(deadline_ns - now));
      continue;
    }
    // On time: sleep until just after the next publish is due (or a quarter of the slack more,
    // if it is due already), never past the deadline.
    const std::int64_t wake = std::min(deadline_ns, due > now ? due : now + slack_ns / 4 + 1);
    timespec at{};
    at.tv_sec = static_cast<time_t>(wake / 1'000'000'000);
    at.tv_nsec = static_cast<long>(wake % 1'000'000'000);
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
  }
}

}  // namespace accelcal::protocol
