// A guided session on a carrier that tilts at most 15 degrees ([calibration] reachable_tilt_deg
// and [sim] max_tilt_deg): the daemon proposes only reachable poses, states the predicted error
// over them beside the one over all directions, and ends the session when more reachable poses
// would not help (docs/solver.md#tilt-limited-carriers).
//
// One seed by default. ACCELCAL_TILT_SEEDS=1-20 runs the measurement of docs/performance.md
// (#tilt-limited-carriers) over those seeds, printing a line per seed, and checks the targets
// over them (achieved <= the predicted 90 % bound on at least 90 % of the seeds).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "calib/error_metric.hpp"
#include "calib/next_best.hpp"
#include "calib/stored_uncertainty.hpp"
#include "common/run_program.hpp"
#include "daemon_process.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "sim/sensor_model.hpp"
#include "true_up.hpp"

namespace accelcal::test {
namespace {

constexpr double kTiltDeg = 15.0;

// The seeds to run: ACCELCAL_TILT_SEEDS ("A-B" or one number), else one.
std::vector<std::uint64_t> seeds_to_run() {
  std::vector<std::uint64_t> seeds;
  const char* env = std::getenv("ACCELCAL_TILT_SEEDS");
  if (env == nullptr || *env == '\0')
    return {3};
  const std::string text(env);
  const auto dash = text.find('-');
  const std::uint64_t first = std::stoull(text.substr(0, dash));
  const std::uint64_t last = dash == std::string::npos ? first : std::stoull(text.substr(dash + 1));
  for (std::uint64_t s = first; s <= last; ++s)
    seeds.push_back(s);
  return seeds;
}

struct TiltRun {
  std::uint64_t seed = 0;
  std::size_t holds = 0;         // orientation and revisit events: the poses held
  std::size_t orientations = 0;  // distinct ones
  bool ended_by_itself = false;  // the session finished without ?FINISH
  bool accepted = false;
  std::string reason;
  double predicted_all_mg = NAN;
  double predicted_reachable_mg = NAN;
  double achieved_all_mg = NAN;
  double achieved_reachable_mg = NAN;
  double bound_reachable_mg = NAN;  // reachable.predicted_bound_mg: 90 % below it
  bool asked_long_holds = false;    // the started event asked for reachable_hold_s holds
  Eigen::Vector2d tilt_plane_offset_mg = Eigen::Vector2d::Constant(NAN);
  // Its RMS length as the stored covariance predicts it (calib::predicted_tilt_error_mg).
  double tilt_error_predicted_mg = NAN;
  std::vector<std::string> prior_dominated;
  double max_tilt_held_deg = 0.0;  // of the poses held, from lying level (true frame)
  bool progress_had_both = false;  // a "solution" event carried both predicted figures
  std::string shown;               // what `accelctl show` printed of the stored calibration
};

TiltRun run_tilt_session(std::uint64_t seed) {
  TiltRun run;
  run.seed = seed;
  TempDir dir;
  const Calibration truth = sim::random_mpu6050_error(seed, InputUnits::kG);
  io::save_calibration(dir.path() / "truth.json", truth);
  // The operator would hold up to 20 poses: the session, not the operator, ends it. No target:
  // what ends it is that more reachable poses would not help.
  std::string config = fast_sim_config(dir.path());
  config.replace(config.find("seed = 7\n"), 9,
                 fmt::format("seed = {}\nposes = 20\nmax_tilt_deg = {}\ntruth = \"{}\"\n", seed,
                             kTiltDeg, (dir.path() / "truth.json").string()));
  config.replace(config.find("target_error_mg = 0\n"), 20,
                 fmt::format("target_error_mg = 0\nreachable_tilt_deg = {}\n", kTiltDeg));

  DaemonProcess daemon(dir.path(), config);
  EXPECT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  c.send_line("?CALIBRATE;\n");
  std::optional<protocol::CalResult> result;
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (!result && std::chrono::steady_clock::now() < deadline) {
    auto m = c.read(1s);
    if (!m)
      continue;
    if (auto* p = std::get_if<protocol::CalProgress>(&*m)) {
      if (p->event == "orientation" || p->event == "revisit") {
        ++run.holds;
        run.orientations = p->orientations;
        if (p->gravity) {
          const Eigen::Vector3d up =
              true_up(truth, Eigen::Vector3d((*p->gravity)[0], (*p->gravity)[1], (*p->gravity)[2]));
          run.max_tilt_held_deg = std::max(run.max_tilt_held_deg,
                                           std::acos(std::clamp(up.z(), -1.0, 1.0)) * 180 / M_PI);
        }
      }
      if (p->event == "solution" && p->predicted_error_mg && p->reachable_predicted_error_mg &&
          p->reachable_tilt_deg == kTiltDeg && p->prior_dominated)
        run.progress_had_both = true;
      if (p->event == "started" && p->message &&
          p->message->find("hold each pose still for 10 s") != std::string::npos)
        run.asked_long_holds = true;
      if (p->event == "solving" && run.holds > 0)
        run.ended_by_itself = true;
    } else if (auto* r = std::get_if<protocol::CalResult>(&*m)) {
      result = *r;
    }
  }
  EXPECT_TRUE(result) << "seed " << seed << ": no CAL_RESULT\n" << daemon.log();
  if (!result)
    return run;
  run.accepted = result->accepted;
  run.reason = result->reason;
  if (result->calibration.is_null())
    return run;
  const Calibration solved = io::calibration_from_json(result->calibration, "CAL_RESULT");
  run.predicted_all_mg = solved.quality.predicted_rms_error_mg;
  run.prior_dominated = solved.prior_dominated;
  const double reference = solved.temperature ? solved.temperature->reference_c : NAN;
  run.achieved_all_mg = calib::achieved_rms_error_mg(solved, truth, reference);
  if (solved.reachable) {
    run.predicted_reachable_mg = solved.reachable->predicted_rms_error_mg;
    run.bound_reachable_mg = solved.reachable->predicted_bound_mg;
    // The reachable cap in the truth's frame: the simulated carrier rests level, +Z up.
    run.achieved_reachable_mg = calib::achieved_rms_error_mg(
        solved, truth, calib::fibonacci_cap(2000, Eigen::Vector3d::UnitZ(), kTiltDeg), reference);
  }
  // The offsets along the tilt plane: the horizontal part of the corrected reading when the
  // carrier rests level (what its tilt reading is made of).
  const Eigen::Vector3d g_up = truth.gravity_mps2 * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d reading = truth.matrix.inverse() * g_up + truth.bias;
  const Eigen::Vector3d error = solved.apply(reading, reference) - g_up;
  run.tilt_plane_offset_mg = 1000.0 / truth.gravity_mps2 * error.head<2>();
  if (const auto u = calib::stored_uncertainty(solved); u && solved.reachable)
    run.tilt_error_predicted_mg = calib::predicted_tilt_error_mg(*u, solved.reachable->up);
  // Stored where the configuration says.
  if (run.accepted) {
    const Calibration stored = io::load_calibration(daemon.state_dir() / "calibration.json");
    EXPECT_TRUE(stored.reachable.has_value());
    run.shown = run_program({ACCELCTL_PATH, "--socket", daemon.socket_path().string(), "show"},
                            RunOptions{.stdin_file = {}, .merge_stderr = true, .timeout = 10s})
                    .out;
    // With the truth, accelctl show states the achieved error over the reachable directions
    // too (its cap around the stored resting up, within milliradians of the true one).
    const std::string against =
        run_program({ACCELCTL_PATH, "--socket", daemon.socket_path().string(), "show", "--truth",
                     (dir.path() / "truth.json").string()},
                    RunOptions{.stdin_file = {}, .merge_stderr = true, .timeout = 10s})
            .out;
    const std::string reachable_line = "achieved RMS error ";
    const auto at = against.find(" mg over the reachable directions (predicted ");
    EXPECT_NE(at, std::string::npos) << against;
    if (at != std::string::npos) {
      const auto from = against.rfind(reachable_line, at) + reachable_line.size();
      const double shown_mg = std::stod(against.substr(from, at - from));
      EXPECT_NEAR(shown_mg, run.achieved_reachable_mg, 0.05 * run.achieved_reachable_mg + 0.01)
          << against;
    }
    if (stored.reachable) {
      // accelctl show states the reachable figure beside the one over all directions, and
      // names what rests on the prior.
      EXPECT_NE(run.shown.find(
                    fmt::format("reachable:  up within {:.1f} deg", stored.reachable->tilt_deg)),
                std::string::npos)
          << run.shown;
      EXPECT_NE(run.shown.find(fmt::format("predicted RMS error {:.3f} mg over those directions",
                                           stored.reachable->predicted_rms_error_mg)),
                std::string::npos)
          << run.shown;
      EXPECT_NE(run.shown.find("at rest:    the tilt reading's predicted error"), std::string::npos)
          << run.shown;
      if (!stored.prior_dominated.empty()) {
        EXPECT_NE(run.shown.find("resting on the datasheet prior"), std::string::npos) << run.shown;
        EXPECT_NE(run.shown.find(" " + stored.prior_dominated.front()), std::string::npos)
            << run.shown;
      }
    }
  }
  return run;
}

TEST(DaemonTiltLimitedCarrier, GuidedSessionEndsInFewPosesAndItsReachablePredictionCovers) {
  const std::vector<std::uint64_t> seeds = seeds_to_run();
  std::vector<TiltRun> runs;
  for (const std::uint64_t seed : seeds) {
    runs.push_back(run_tilt_session(seed));
    const TiltRun& r = runs.back();
    std::string pd;
    for (const auto& name : r.prior_dominated)
      pd += (pd.empty() ? "" : " ") + name;
    std::printf(
        "seed %2llu: %zu poses (%zu distinct, max tilt %.1f deg)%s; reachable achieved %.3f mg "
        "predicted %.3f mg RMS%s, 90 %% bound %.3f mg%s; all directions achieved %.2f mg predicted "
        "%.2f mg; tilt-plane offset %+.3f %+.3f mg (predicted RMS %.3f); prior_dominated: %s\n",
        static_cast<unsigned long long>(r.seed), r.holds, r.orientations, r.max_tilt_held_deg,
        r.ended_by_itself ? "" : " (not ended by itself)", r.achieved_reachable_mg,
        r.predicted_reachable_mg, r.achieved_reachable_mg <= r.predicted_reachable_mg ? "" : " (>)",
        r.bound_reachable_mg, r.achieved_reachable_mg <= r.bound_reachable_mg ? "" : " (!)",
        r.achieved_all_mg, r.predicted_all_mg, r.tilt_plane_offset_mg.x(),
        r.tilt_plane_offset_mg.y(), r.tilt_error_predicted_mg, pd.c_str());
  }
  std::size_t covered = 0, under_rms = 0, within_2mg = 0, most_poses = 0;
  double worst_offset_mg = 0.0;
  for (const TiltRun& r : runs) {
    covered += r.achieved_reachable_mg <= r.bound_reachable_mg ? 1 : 0;
    under_rms += r.achieved_reachable_mg <= r.predicted_reachable_mg ? 1 : 0;
    const double offset = r.tilt_plane_offset_mg.cwiseAbs().maxCoeff();
    within_2mg += offset <= 2.0 ? 1 : 0;
    worst_offset_mg = std::max(worst_offset_mg, offset);
    most_poses = std::max(most_poses, r.holds);
  }
  std::printf(
      "%zu seeds: at most %zu poses; reachable achieved <= predicted 90 %% bound on %zu (<= RMS "
      "on %zu); tilt-plane offsets within 2 mg on %zu (worst %.2f mg)\n",
      runs.size(), most_poses, covered, under_rms, within_2mg, worst_offset_mg);
  for (const TiltRun& r : runs) {
    SCOPED_TRACE(fmt::format("seed {}: {}", r.seed, r.reason));
    EXPECT_TRUE(r.accepted);
    EXPECT_TRUE(r.ended_by_itself) << "the session did not end when more poses would not help";
    EXPECT_NE(r.reason.find("over the directions within 15 deg of rest"), std::string::npos);
    EXPECT_LE(r.holds, 8u);
    EXPECT_GE(r.orientations, 3u);
    // The carrier never held a pose beyond its limit (the noise of a hold's mean aside).
    EXPECT_LT(r.max_tilt_held_deg, kTiltDeg + 0.5);
    EXPECT_TRUE(r.progress_had_both) << "no solution event with both predicted figures";
    EXPECT_TRUE(r.asked_long_holds) << "the started event did not ask for 10-second holds";
    // The bound is above the RMS: over a cap one or two combinations carry most of the error.
    EXPECT_GT(r.bound_reachable_mg, r.predicted_reachable_mg);
    EXPECT_LT(r.bound_reachable_mg, 2.0 * r.predicted_reachable_mg);
    // Small tilts cannot see the cross-axis terms: they stay at their priors, and the error
    // over all directions (where the carrier never points) is far above the reachable one.
    EXPECT_FALSE(r.prior_dominated.empty());
    EXPECT_GT(r.predicted_all_mg, 3.0 * r.predicted_reachable_mg);
    EXPECT_LE(std::abs(r.tilt_plane_offset_mg.x()), 2.0);
    EXPECT_LE(std::abs(r.tilt_plane_offset_mg.y()), 2.0);
    // ... and within three times the predicted RMS of the tilt reading's error at rest.
    EXPECT_LE(r.tilt_plane_offset_mg.norm(), 3.0 * r.tilt_error_predicted_mg);
  }
  // The 90 % bound covers at least 90 % of the seeds (the RMS, about 85 %: the error over a cap
  // does not concentrate at it).
  EXPECT_GE(static_cast<double>(covered), 0.9 * static_cast<double>(runs.size()))
      << covered << " of " << runs.size() << " seeds covered";
}

}  // namespace
}  // namespace accelcal::test
