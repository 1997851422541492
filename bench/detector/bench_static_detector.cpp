// Throughput of the static detector (target: >= 20 M samples/s) and of the simulator that feeds
// the other rooms' tests and benchmarks. Figures: docs/performance.md, section "signal".
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "calib/orientation_set.hpp"
#include "calib/static_detector.hpp"
#include "sim/simulated_accelerometer.hpp"

namespace {

using accelcal::Sample;
using accelcal::Segment;
namespace sim = accelcal::sim;
namespace calib = accelcal::calib;

// About 10 minutes at 100 Hz of random poses (3 s holds, 1.5 s turns), in raw counts.
const std::vector<Sample>& simulated_stream() {
  static const std::vector<Sample> samples = [] {
    sim::OperatorScript script;
    script.poses = sim::random_poses(130, 1);
    script.motion = sim::MotionOptions::hand_held();
    sim::SimulatedAccelerometer acc(
        sim::Operator(script),
        sim::SensorModel(sim::random_mpu6050_error(1, accelcal::InputUnits::kRaw)));
    return acc.generate_all();
  }();
  return samples;
}

void run_detector(benchmark::State& state, const std::vector<Sample>& samples) {
  std::size_t segments = 0;
  for (auto _ : state) {
    calib::StaticDetector detector;
    for (const Sample& s : samples)
      if (auto seg = detector.push(s))
        ++segments;
    if (detector.flush())
      ++segments;
    benchmark::DoNotOptimize(segments);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
  state.counters["segments"] =
      static_cast<double>(segments) / static_cast<double>(state.iterations());
}

void BM_DetectorSimulated(benchmark::State& state) {
  run_detector(state, simulated_stream());
}
BENCHMARK(BM_DetectorSimulated)->Unit(benchmark::kMillisecond);

void BM_DetectorXsens(benchmark::State& state) {
  const std::filesystem::path path =
      std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_acc.mat";
  static const std::vector<Sample> samples = [&] {
    std::vector<Sample> out;
    std::ifstream in(path);
    double t = 0, x = 0, y = 0, z = 0;
    while (in >> t >> x >> y >> z) {
      Sample s;
      s.t_s = t;
      s.v = {x, y, z};
      out.push_back(s);
    }
    return out;
  }();
  if (samples.empty()) {
    state.SkipWithError("xsens_acc.mat absent");
    return;
  }
  run_detector(state, samples);
}
BENCHMARK(BM_DetectorXsens)->Unit(benchmark::kMillisecond);

// Detector plus orientation set, the whole front end of a calibration on one stream.
void BM_DetectorAndOrientationSet(benchmark::State& state) {
  const std::vector<Sample>& samples = simulated_stream();
  for (auto _ : state) {
    calib::StaticDetector detector;
    calib::OrientationSetOptions o;
    o.centre_mode = calib::CentreMode::kAuto;
    calib::OrientationSet set(o);
    for (const Sample& s : samples)
      if (auto seg = detector.push(s))
        set.add(*seg);
    benchmark::DoNotOptimize(set.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
}
BENCHMARK(BM_DetectorAndOrientationSet)->Unit(benchmark::kMillisecond);

// The simulator's own speed (samples/s), for those who generate long sessions.
void BM_SimulatedAccelerometer(benchmark::State& state) {
  sim::OperatorScript script;
  script.poses = sim::random_poses(50, 2);
  script.motion = sim::MotionOptions::hand_held();
  script.motion.jolt_probability = 0.2;
  for (auto _ : state) {
    sim::SimulatedAccelerometer acc(sim::Operator(script),
                                    sim::SensorModel(sim::random_mpu6050_error(2)));
    for (int i = 0; i < 10000; ++i)
      benchmark::DoNotOptimize(acc.next());
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_SimulatedAccelerometer)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
