// Cost of the in-service health check (calib::HealthMonitor, issue 12 item 4) per sample: the
// daemon pushes every sample outside sessions, so at 1 kHz the share of a core is
// 1000 x (time per sample). Target: < 0.2 % of a core at 1 kHz (2 us per sample).
// Figures: docs/performance.md, section "health".
#include <benchmark/benchmark.h>

#include <vector>

#include "calib/health_monitor.hpp"
#include "sim/random.hpp"
#include "sim/sensor_model.hpp"

namespace {

namespace calib = accelcal::calib;
namespace sim = accelcal::sim;
using accelcal::Sample;

// 60 s at 1 kHz of a still sensor (a check every 10 s), tilted, with 3.5 mg noise.
const std::vector<Sample>& still_stream() {
  static const std::vector<Sample> samples = [] {
    const sim::SensorModel sensor(sim::random_mpu6050_error(1, accelcal::InputUnits::kG));
    sim::Random rng(1);
    std::vector<Sample> out;
    const Eigen::Vector3d up = Eigen::Vector3d(0.3, -0.4, 0.87).normalized();
    for (int i = 0; i < 60000; ++i) {
      Sample s;
      s.t_s = i * 1e-3;
      s.temp_c = 30.0;
      s.v = sensor.measure(up, s.temp_c, rng);
      out.push_back(s);
    }
    return out;
  }();
  return samples;
}

void BM_HealthMonitor1kHz(benchmark::State& state) {
  const auto& samples = still_stream();
  calib::HealthMonitor monitor;
  accelcal::Calibration cal = sim::random_mpu6050_error(1, accelcal::InputUnits::kG);
  cal.quality.predicted_rms_error_mg = 0.5;
  monitor.set_calibration(cal);
  std::size_t checks = 0;
  double t0 = 0.0;  // each pass continues the stream's clock (time never goes back)
  for (auto _ : state) {
    for (Sample s : samples) {
      s.t_s += t0;
      if (monitor.push(s))
        ++checks;
    }
    t0 += 60.0;
    benchmark::DoNotOptimize(checks);
  }
  const auto n = state.iterations() * static_cast<std::int64_t>(samples.size());
  state.SetItemsProcessed(n);
  state.counters["checks"] = static_cast<double>(checks) / static_cast<double>(state.iterations());
  // Share of one core at 1 kHz, in percent: (seconds per sample) x 1000 samples/s x 100.
  // kIsRate | kInvert: elapsed seconds / value = (seconds per sample) x 1e5 (printed with an
  // SI suffix: 4.6m is 0.0046 %).
  state.counters["core_pct_at_1kHz"] = benchmark::Counter(
      static_cast<double>(n) / 1e5, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_HealthMonitor1kHz)->Unit(benchmark::kMillisecond);

}  // namespace
