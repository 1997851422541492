// The shared-memory sample ring (lib/protocol/sample_ring.hpp).
//   BM_Publish/R            one publish (seqlock write + FUTEX_WAKE) with R reader threads
//                           blocked in next(): the kernel wakes each of them, so R counts.
//   BM_Delivery1kHz/R/P     R reader threads, the writer publishing at 1 kHz as the daemon does.
//                           P = 0: readers block in next() (FUTEX_WAIT, woken per record);
//                           P > 0: readers poll, sleeping P ms then draining with next(0ms)
//                           (no futex: the writer wakes nobody).
//                           Counters: writer_cpu_pct (the writer thread's CPU time per wall
//                           time, % of one core), p50_us / p99_us / max_us (publish to reader,
//                           CLOCK_MONOTONIC), lost (records the readers missed, summed).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <memory>
#include <thread>
#include <vector>

#include "protocol/sample_ring.hpp"

namespace {

using accelcal::UniqueFd;
using accelcal::protocol::BinarySample;
using accelcal::protocol::SampleRingReader;
using accelcal::protocol::SampleRingWriter;
using namespace std::chrono_literals;

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  ::clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// R threads, each with its own read-only mapping, reading until told to stop; latencies (ns)
// from the record's t_mono_ns to its arrival are kept when `latencies` is set.
class Readers {
 public:
  Readers(const SampleRingWriter& writer, int count, bool keep_latencies,
          std::chrono::milliseconds poll_period = 0ms) {
    latencies_.resize(static_cast<std::size_t>(count));
    lost_.resize(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
      threads_.emplace_back([this, i, keep_latencies, poll_period, fd = ::dup(writer.fd())] {
        SampleRingReader reader{UniqueFd(fd)};
        auto& mine = latencies_[static_cast<std::size_t>(i)];
        ready_.fetch_add(1);
        while (!stop_.load(std::memory_order_relaxed)) {
          if (poll_period > 0ms)
            std::this_thread::sleep_for(poll_period);
          // Blocking: one record per wake-up. Polling: all there is, then sleep again.
          for (auto record = reader.next(poll_period > 0ms ? 0ms : 50ms); record;
               record = poll_period > 0ms ? reader.next(0ms) : std::nullopt) {
            if (keep_latencies && record->t_mono_ns > 0)
              mine.push_back(clock_ns(CLOCK_MONOTONIC) - record->t_mono_ns);
          }
        }
        lost_[static_cast<std::size_t>(i)] = reader.lost();
      });
    }
    while (ready_.load() < count)
      std::this_thread::sleep_for(1ms);
    std::this_thread::sleep_for(20ms);  // let them all reach FUTEX_WAIT
  }
  ~Readers() { stop(); }
  void stop() {
    stop_ = true;
    for (auto& t : threads_)
      if (t.joinable())
        t.join();
  }
  std::vector<std::int64_t> all_latencies() const {
    std::vector<std::int64_t> all;
    for (const auto& l : latencies_)
      all.insert(all.end(), l.begin(), l.end());
    std::sort(all.begin(), all.end());
    return all;
  }
  std::uint64_t lost() const {
    std::uint64_t sum = 0;
    for (const auto l : lost_)
      sum += l;
    return sum;
  }

 private:
  std::vector<std::thread> threads_;
  std::vector<std::vector<std::int64_t>> latencies_;
  std::vector<std::uint64_t> lost_;
  std::atomic<int> ready_{0};
  std::atomic<bool> stop_{false};
};

// Args: readers, ring version (2: ACS2 records in 96-byte slots; 1: ACS1 in 64-byte slots, the
// record cut from the ACS2 one on each publish).
void BM_Publish(benchmark::State& state) {
  SampleRingWriter writer(4096, state.range(1) == 1 ? accelcal::protocol::ring_layout::kSlotsV1
                                                    : accelcal::protocol::ring_layout::kSlotsV2);
  Readers readers(writer, static_cast<int>(state.range(0)), false);
  BinarySample record;
  for (auto _ : state) {
    ++record.seq;
    writer.publish(record);
  }
  readers.stop();
  state.counters["lost"] = static_cast<double>(readers.lost());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Publish)
    ->ArgsProduct({{0, 1, 64}, {2, 1}})
    ->ArgNames({"readers", "version"})
    ->UseRealTime();

void BM_Delivery1kHz(benchmark::State& state) {
  constexpr int kRecords = 3000;  // 3 s at 1 kHz
  for (auto _ : state) {
    SampleRingWriter writer(4096);
    Readers readers(writer, static_cast<int>(state.range(0)), true,
                    std::chrono::milliseconds(state.range(1)));
    const std::int64_t wall_start = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t cpu_start = clock_ns(CLOCK_THREAD_CPUTIME_ID);
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    BinarySample record;
    for (int i = 0; i < kRecords; ++i) {
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      record.seq = static_cast<std::uint64_t>(i);
      record.t_mono_ns = clock_ns(CLOCK_MONOTONIC);
      writer.publish(record);
    }
    const double cpu_ns = static_cast<double>(clock_ns(CLOCK_THREAD_CPUTIME_ID) - cpu_start);
    const double wall_ns = static_cast<double>(clock_ns(CLOCK_MONOTONIC) - wall_start);
    std::this_thread::sleep_for(50ms);  // the last record reaches every reader
    readers.stop();
    const auto latencies = readers.all_latencies();
    auto percentile_us = [&](double p) {
      if (latencies.empty())
        return 0.0;
      const auto index = static_cast<std::size_t>(p * static_cast<double>(latencies.size() - 1));
      return static_cast<double>(latencies[index]) * 1e-3;
    };
    state.counters["writer_cpu_pct"] = 100.0 * cpu_ns / wall_ns;
    state.counters["p50_us"] = percentile_us(0.50);
    state.counters["p99_us"] = percentile_us(0.99);
    state.counters["max_us"] = percentile_us(1.0);
    state.counters["delivered"] = static_cast<double>(latencies.size());
    state.counters["lost"] = static_cast<double>(readers.lost());
  }
}
BENCHMARK(BM_Delivery1kHz)
    ->Args({1, 0})
    ->Args({64, 0})
    ->Args({64, 5})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
