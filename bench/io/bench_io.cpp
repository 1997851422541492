// Sample reader and writer throughput, and the whole `accelcal solve` pipeline in process
// (read + detect + orientations + solve) on xsens_acc.mat (51,175 lines). Falls back to a
// synthetic file of the same shape when the shared data are absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <sstream>

#include "calib/orientation_set.hpp"
#include "calib/solver.hpp"
#include "calib/static_detector.hpp"
#include "io/calibration_json.hpp"
#include "io/input_limits.hpp"
#include "io/sample_reader.hpp"
#include "io/sample_writer.hpp"
#include "io/whole_file.hpp"

namespace {

using namespace accelcal;

const std::filesystem::path kXsens =
    std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_acc.mat";

// The xsens file's text, or 51,175 lines in its format ("%e" columns).
const std::string& recording_text() {
  static const std::string text = [] {
    if (std::filesystem::exists(kXsens))
      return io::read_whole_file(kXsens.string(), io::kMaxSampleFileBytes);
    std::string t;
    char line[128];
    for (int i = 0; i < 51175; ++i) {
      std::snprintf(line, sizeof line, "%e %e %e %e\n", 0.03 + 0.01 * i, 33124.0 + (i % 13),
                    33275.0 - (i % 7), 36400.0 + (i % 5));
      t += line;
    }
    return t;
  }();
  return text;
}

void BM_ParseSamples(benchmark::State& state) {
  const std::string& text = recording_text();
  std::size_t n = 0;
  for (auto _ : state) {
    const io::SampleFile f = io::parse_samples(text, "bench");
    n = f.samples.size();
    benchmark::DoNotOptimize(f.samples.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ParseSamples)->Unit(benchmark::kMillisecond);

void BM_ReadSamplesFromFile(benchmark::State& state) {
  if (!std::filesystem::exists(kXsens)) {
    state.SkipWithError("xsens_acc.mat absent");
    return;
  }
  for (auto _ : state) {
    const io::SampleFile f = io::read_samples(kXsens.string());
    benchmark::DoNotOptimize(f.samples.data());
  }
  state.SetItemsProcessed(state.iterations() * 51175);
}
BENCHMARK(BM_ReadSamplesFromFile)->Unit(benchmark::kMillisecond);

void BM_WriteSamples(benchmark::State& state) {
  const io::SampleFile f = io::parse_samples(recording_text(), "bench");
  for (auto _ : state) {
    std::ostringstream out;
    io::SampleWriter w(out, {});
    for (const Sample& s : f.samples)
      w.write(s);
    benchmark::DoNotOptimize(out.str().size());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.samples.size()));
}
BENCHMARK(BM_WriteSamples)->Unit(benchmark::kMillisecond);

// What `accelcal solve --units raw FILE` does between its argument parsing and its output.
void BM_SolvePipelineXsens(benchmark::State& state) {
  const std::string& text = recording_text();
  std::size_t orientations = 0;
  for (auto _ : state) {
    const io::SampleFile f = io::parse_samples(text, "bench");
    calib::StaticDetector detector;
    calib::OrientationSetOptions so;
    so.max_angle_deg = 1.0;
    so.centre_mode = calib::CentreMode::kAuto;
    calib::OrientationSet set(so);
    for (const Sample& s : f.samples) {
      if (auto seg = detector.push(s))
        set.add(*seg);
    }
    if (auto seg = detector.flush())
      set.add(*seg);
    calib::SolverOptions opt;
    opt.units = InputUnits::kRaw;
    opt.gravity_mps2 = 9.81744;
    const calib::SolveResult r = calib::solve(set.orientations(), opt);
    const std::string json = io::calibration_to_text(r.calibration);
    benchmark::DoNotOptimize(json.data());
    orientations = set.size();
  }
  state.counters["orientations"] = static_cast<double>(orientations);
}
BENCHMARK(BM_SolvePipelineXsens)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
