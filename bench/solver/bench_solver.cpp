// Solver and corrector speed: `auto` solve of N simulated MPU6050 holds (target: N = 50 under
// 2 ms), the models side by side, and the Corrector's throughput.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>

#include "calib/corrector.hpp"
#include "calib/error_bound.hpp"
#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

std::vector<Orientation> make_holds(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const test::Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> holds;
  for (int i = 0; i < n; ++i)
    holds.push_back(test::make_hold(t, test::random_direction(rng), {}, rng));
  return holds;
}

void run_solve(benchmark::State& state, Model model, bool next_best, bool select = true) {
  const auto holds = make_holds(static_cast<int>(state.range(0)), 7);
  SolverOptions o;
  o.model = model;
  o.select_model = select;
  if (!next_best)
    o.next_best_candidates = 0;
  for (auto _ : state) {
    SolveResult r = solve(holds, o);
    benchmark::DoNotOptimize(r);
    if (!r.accepted)
      state.SkipWithError(r.reason.c_str());
  }
}

void BM_SolveAuto(benchmark::State& s) {
  run_solve(s, Model::kAuto, true);
}
void BM_SolveAutoNoNextBest(benchmark::State& s) {
  run_solve(s, Model::kAuto, false);
}
// The cost of model selection (2 x N leave-one-hold-out refits from N >= 9 distinct holds).
void BM_SolveAutoNoSelection(benchmark::State& s) {
  run_solve(s, Model::kAuto, true, false);
}
void BM_SolveFull(benchmark::State& s) {
  run_solve(s, Model::kFull, true);
}
void BM_SolveBiasScale(benchmark::State& s) {
  run_solve(s, Model::kBiasScale, true);
}
BENCHMARK(BM_SolveAuto)->Arg(3)->Arg(6)->Arg(12)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveAutoNoSelection)->Arg(12)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveAutoNoNextBest)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveFull)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveBiasScale)->Arg(50)->Unit(benchmark::kMicrosecond);

// A carrier that tilts at most 15 degrees: a rest hold and N - 1 at 14.5 degrees around it, the
// session's running solve (the reachable cap of 400 points, its error weight, the 90 % bound and
// guidance over the cap's outer band).
void BM_SolveTiltLimited(benchmark::State& state) {
  std::mt19937_64 rng(7);
  const test::Truth t = test::random_mpu6050(rng);
  const auto holds =
      test::rest_and_tilted_holds(t, static_cast<int>(state.range(0)) - 1, 14.5, 0.0, rng);
  SolverOptions o;
  o.reachable_tilt_deg = 15.0;
  for (auto _ : state) {
    SolveResult r = solve(holds, o);
    benchmark::DoNotOptimize(r);
    if (!r.calibration.reachable)
      state.SkipWithError(r.reason.c_str());
  }
}
BENCHMARK(BM_SolveTiltLimited)->Arg(7)->Unit(benchmark::kMicrosecond);

// The bound alone, for 12 parameters (two symmetric eigen-decompositions).
void BM_ErrorBound90(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd a(12, 12), b(12, 12);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      a(i, j) = normal(rng);
      b(i, j) = normal(rng);
    }
  const Eigen::MatrixXd c = a * a.transpose(), q = b.transpose() * b;
  for (auto _ : state)
    benchmark::DoNotOptimize(error_bound_90(q, c));
}
BENCHMARK(BM_ErrorBound90)->Unit(benchmark::kMicrosecond);

void BM_CorrectorInterleaved(benchmark::State& state) {
  Calibration c;
  c.matrix << 9.9, 0.1, -0.2, 0.0, 9.7, 0.05, 0.0, 0.0, 9.8;
  c.bias = Eigen::Vector3d(0.03, -0.04, 0.08);
  const Corrector corr(c);
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<double> in(3 * n, 0.5), out(3 * n);
  for (auto _ : state) {
    corr.apply_interleaved(in.data(), out.data(), n);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_CorrectorInterleaved)->Arg(4096);

void BM_CorrectorVectors(benchmark::State& state) {
  const Corrector corr(Eigen::Matrix3d::Identity() * 9.8, Eigen::Vector3d(0.01, 0.02, 0.03));
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<Eigen::Vector3d> in(n, Eigen::Vector3d(0.1, 0.2, 0.9)), out(n);
  for (auto _ : state) {
    corr.apply(in, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_CorrectorVectors)->Arg(4096);

}  // namespace
}  // namespace accelcal::calib

BENCHMARK_MAIN();
