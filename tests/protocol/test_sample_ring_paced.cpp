// SampleRingReader::next_paced: a reader that sleeps to the writer's cadence instead of waiting
// in FUTEX_WAIT still gets every record in order, and still finds a writer that paused.
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "protocol/sample_ring.hpp"

namespace accelcal::protocol {
namespace {

using namespace std::chrono_literals;

BinarySample record(std::uint64_t n) {
  BinarySample r;
  r.seq = n;
  r.acc_mps2 = {static_cast<float>(n), 0.0f, 9.80665f};
  return r;
}

// Publishes `count` records from `first`, one every `period` on an absolute grid.
void publish_paced(SampleRingWriter& writer, std::uint64_t first, std::uint64_t count,
                   std::chrono::nanoseconds period) {
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  for (std::uint64_t n = first; n < first + count; ++n) {
    next.tv_nsec += static_cast<long>(period.count());
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    writer.publish(record(n));
  }
}

TEST(SampleRingPaced, GetsEveryRecordInOrderAtTheWritersPace) {
  SampleRingWriter writer(1024);
  SampleRingReader reader(UniqueFd(::dup(writer.fd())));
  constexpr std::uint64_t kRecords = 400;
  std::thread producer([&] { publish_paced(writer, 0, kRecords, 1ms); });
  std::uint64_t got = 0;
  while (got < kRecords) {
    const auto r = reader.next_paced(2s);
    ASSERT_TRUE(r) << "nothing within 2 s after record " << got;
    EXPECT_EQ(r->seq, got) << "out of order or skipped";
    EXPECT_FLOAT_EQ(r->acc_mps2[0], static_cast<float>(got));
    got = r->seq + 1;
  }
  producer.join();
  EXPECT_EQ(reader.lost(), 0u);
}

TEST(SampleRingPaced, TimesOutWhileTheWriterPausesAndResumesWithIt) {
  SampleRingWriter writer(1024);
  SampleRingReader reader(UniqueFd(::dup(writer.fd())));
  std::atomic<bool> resume{false};
  std::thread producer([&] {
    publish_paced(writer, 0, 50, 1ms);  // enough for the reader to learn the cadence
    while (!resume)
      std::this_thread::sleep_for(1ms);
    publish_paced(writer, 50, 50, 1ms);
  });
  std::uint64_t got = 0;
  while (got < 50) {
    const auto r = reader.next_paced(2s);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->seq, got);
    got = r->seq + 1;
  }
  EXPECT_FALSE(reader.next_paced(30ms)) << "a record while the writer was paused";
  resume = true;
  while (got < 100) {
    const auto r = reader.next_paced(2s);
    ASSERT_TRUE(r) << "the paused writer's next records never arrived (after " << got << ")";
    EXPECT_EQ(r->seq, got);
    got = r->seq + 1;
  }
  producer.join();
  EXPECT_EQ(reader.lost(), 0u);
}

}  // namespace
}  // namespace accelcal::protocol
