// Recovery of known truths: `accelcal simulate` writes a session and its true calibration,
// `accelcal solve` must find that calibration within (a small multiple of) its own predicted
// error.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
#include "calib/next_best.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "run_tool.hpp"

namespace accelcal::tool::testing {
namespace {

struct Recovery {
  double achieved_mg = 0.0;
  double predicted_mg = 0.0;
  Calibration cal;
  Calibration truth;
};

Recovery simulate_and_solve(const Scratch& s, std::vector<std::string> simulate_args,
                            std::vector<std::string> solve_args = {}) {
  simulate_args.insert(simulate_args.begin(), "simulate");
  for (const char* a : {"--truth-out", "truth.json", "-o", "session.csv"})
    simulate_args.emplace_back(a);
  simulate_args[simulate_args.size() - 3] = (s / "truth.json").string();
  simulate_args.back() = (s / "session.csv").string();
  const ToolRun sim = s.run(simulate_args);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  solve_args.insert(solve_args.begin(), {"solve", (s / "session.csv").string()});
  const ToolRun solved = s.run(solve_args);
  EXPECT_EQ(solved.exit_code, 0) << solved.err;
  Recovery r;
  r.truth = io::load_calibration(s / "truth.json");
  r.cal = io::parse_calibration(solved.out, "solve stdout");
  r.achieved_mg = calib::achieved_rms_error_mg(r.cal, r.truth);
  r.predicted_mg = r.cal.quality.predicted_rms_error_mg;
  return r;
}

TEST(ToolSolve, RecoversRandomTrueErrorsFromTwentyPoses) {
  for (const char* seed : {"1", "2", "3"}) {
    Scratch s;
    const Recovery r = simulate_and_solve(s, {"--seed", seed, "--poses", "20"});
    // The true error is up to ~100 mg; after calibration it is near the noise bound.
    EXPECT_LT(r.achieved_mg, 1.5) << "seed " << seed;
    EXPECT_LT(r.achieved_mg, 3.0 * r.predicted_mg) << "seed " << seed;
    EXPECT_GT(calib::achieved_rms_error_mg(Calibration::nominal(InputUnits::kG), r.truth), 10.0);
    // One orientation per pose (consecutive poses are >= 30 deg apart); the solver counts as
    // "distinct" only those >= its own angle apart, which random poses may not all be.
    EXPECT_EQ(r.cal.orientations.size(), 20u) << "seed " << seed;
    EXPECT_GE(r.cal.quality.orientations, 15u) << "seed " << seed;
    EXPECT_EQ(r.cal.input_units, InputUnits::kG);
    EXPECT_EQ(r.cal.sensor.kind, "file");
    EXPECT_FALSE(r.cal.created_utc.empty());
  }
}

TEST(ToolSolve, RecoversInCountsAndRawOffsetBinaryUnits) {
  for (const char* units : {"counts", "raw"}) {
    Scratch s;
    const Recovery r = simulate_and_solve(s, {"--seed", "5", "--poses", "20", "--units", units});
    EXPECT_EQ(to_string(r.cal.input_units), std::string(units));  // from the '# units:' comment
    EXPECT_LT(r.achieved_mg, 2.0) << units;
  }
}

// Counts at +-8 g: the range reaches the solver (kappa and the priors, which are in g), the
// calibration says which range it was made at, and its correction in g equals the +-2 g one's.
TEST(ToolSolve, CountsAtAnyRangeWithTheRangeStated) {
  Scratch s;
  const Recovery r8 = simulate_and_solve(
      s, {"--seed", "5", "--poses", "20", "--units", "counts", "--range", "8"}, {"--range-g", "8"});
  EXPECT_EQ(r8.cal.sensor.range_g, 8);
  EXPECT_LT(r8.achieved_mg, 2.0);
  // M maps counts to m/s^2: 4096 counts per g.
  EXPECT_NEAR(r8.cal.matrix(0, 0) * 4096.0 / r8.cal.gravity_mps2, 1.0, 0.05);
  const ToolRun cpg =
      s.run({"solve", "-q", (s / "session.csv").string(), "--counts-per-g", "4096"});
  ASSERT_EQ(cpg.exit_code, 0) << cpg.err;
  const Calibration by_scale = io::parse_calibration(cpg.out, "stdout");
  EXPECT_EQ(by_scale.sensor.range_g, 8);
  EXPECT_TRUE(by_scale.matrix.isApprox(r8.cal.matrix, 1e-9));
}

// The priors are in g whatever the range: with 4 poses (the offsets rest partly on the prior)
// the offsets' standard deviations in g are the same at +-2 g and +-16 g, i.e. in counts they
// scale with the counts per g.
TEST(ToolSolve, PriorsScaleWithTheRange) {
  Scratch s;
  std::vector<double> std_g;
  for (const char* range : {"2", "16"}) {
    const std::string file = (s / (std::string("few") + range + ".csv")).string();
    ASSERT_EQ(s.run({"simulate", "--seed", "8", "--poses", "4", "--units", "counts", "--range",
                     range, "--noise-mg", "3.5", "-o", file})
                  .exit_code,
              0);
    const ToolRun r = s.run({"solve", "-q", file, "--range-g", range});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Calibration cal = io::parse_calibration(r.out, "stdout");
    ASSERT_GE(cal.parameter_names.size(), 9u);
    ASSERT_EQ(cal.parameter_names[8], "b2");
    EXPECT_FALSE(cal.prior_dominated.empty());
    std_g.push_back(cal.parameter_std(8) / (32768.0 / std::stod(range)));  // b2, in g
  }
  EXPECT_NEAR(std_g[1] / std_g[0], 1.0, 0.1) << std_g[0] << " " << std_g[1];
}

TEST(ToolSolve, ARangeTheRestingReadingsCannotFitIsRefused) {
  Scratch s;
  const std::string file = (s / "at8.csv").string();
  ASSERT_EQ(s.run({"simulate", "--seed", "3", "--poses", "8", "--units", "counts", "--range", "8",
                   "-o", file})
                .exit_code,
            0);
  // Said nothing: +-2 g assumed, the holds read about 0.25 g.
  const ToolRun assumed = s.run({"solve", file});
  EXPECT_EQ(assumed.exit_code, 2);
  EXPECT_NE(assumed.err.find("reads |a| ="), std::string::npos) << assumed.err;
  EXPECT_NE(assumed.err.find(" g at 16384 counts per g, +-2 g"), std::string::npos) << assumed.err;
  EXPECT_NE(assumed.err.find("say --range-g 8"), std::string::npos) << assumed.err;
  EXPECT_TRUE(assumed.out.empty());
  const ToolRun wrong = s.run({"solve", file, "--range-g", "16"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("at8.csv:"), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("+-16 g"), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("say --range-g 8"), std::string::npos) << wrong.err;
  const ToolRun bad_range = s.run({"solve", file, "--range-g", "3"});
  EXPECT_EQ(bad_range.exit_code, 2);
  EXPECT_NE(bad_range.err.find("--range-g"), std::string::npos) << bad_range.err;
  const ToolRun bad_scale = s.run({"solve", file, "--counts-per-g", "-5"});
  EXPECT_EQ(bad_scale.exit_code, 2);
  EXPECT_NE(bad_scale.err.find("--counts-per-g"), std::string::npos) << bad_scale.err;
  const ToolRun not_counts = s.run({"solve", file, "--units", "g", "--range-g", "8"});
  EXPECT_EQ(not_counts.exit_code, 2);
  EXPECT_NE(not_counts.err.find("applies to --units counts"), std::string::npos) << not_counts.err;
}

// Two recordings of one sensor (with datasheet temperature coefficients), at 20 C and 40 C:
// `solve COLD WARM` pools their holds into one calibration with temperature terms that carry
// it to 60 C, where the temperature-blind one from the cold session alone is far off.
TEST(ToolSolve, TwoRecordingsAtTwoTemperaturesGiveTheTemperatureModel) {
  Scratch s;
  const std::string truth = (s / "truth.json").string();
  const std::string cold = (s / "cold.csv").string(), warm = (s / "warm.csv").string();
  ASSERT_EQ(
      s.run({"simulate", "--seed", "21", "--poses", "12", "--tempco", "datasheet", "--temp-profile",
             "constant", "--temp-start", "20", "--truth-out", truth, "-o", cold})
          .exit_code,
      0);
  ASSERT_EQ(s.run({"simulate", "--seed", "22", "--poses", "12", "--truth", truth, "--temp-profile",
                   "constant", "--temp-start", "40", "-o", warm})
                .exit_code,
            0);
  const ToolRun both = s.run({"solve", cold, warm, "--truth", truth, "--at-temp", "60"});
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const Calibration cal = io::parse_calibration(both.out, "stdout");
  ASSERT_TRUE(cal.temperature);
  EXPECT_NEAR(cal.temperature->min_seen_c, 20.0, 0.01);
  EXPECT_NEAR(cal.temperature->max_seen_c, 40.0, 0.01);
  EXPECT_EQ(cal.orientations.size(), 24u);
  EXPECT_NE(cal.sensor.source.find("warm.csv"), std::string::npos);
  EXPECT_NE(both.err.find("achieved error at 60.0 C"), std::string::npos) << both.err;
  const Calibration t = io::load_calibration(truth);
  EXPECT_LT(calib::achieved_rms_error_mg(cal, t, 60.0), 2.0);
  EXPECT_LT(calib::achieved_rms_error_mg(cal, t, 30.0), 1.0);

  const ToolRun blind = s.run({"solve", "-q", cold, "--temperature", "off"});
  ASSERT_EQ(blind.exit_code, 0) << blind.err;
  const Calibration b = io::parse_calibration(blind.out, "stdout");
  EXPECT_FALSE(b.temperature);
  EXPECT_GT(calib::achieved_rms_error_mg(b, t, 60.0),
            5.0 * calib::achieved_rms_error_mg(cal, t, 60.0));

  // Pooling needs each recording's temperature.
  std::string text = slurp(warm), stripped;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line[0] != '#')
      line = line.substr(0, line.rfind(','));  // temp_c is the last column (header too)
    stripped += line + "\n";
    pos = end == std::string::npos ? text.size() : end + 1;
  }
  spit(s / "no-temp.csv", stripped);
  const ToolRun refused = s.run({"solve", cold, (s / "no-temp.csv").string()});
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("no-temp.csv: no temperature column"), std::string::npos)
      << refused.err;
  EXPECT_NE(s.run({"solve", cold, "--temperature", "cold"}).exit_code, 0);
}

TEST(ToolSolve, HandHeldSessionWithJoltsStillCalibrates) {
  Scratch s;
  const Recovery r = simulate_and_solve(
      s, {"--seed", "11", "--poses", "20", "--hand-held", "--jolts", "0.3", "--hold", "4"});
  EXPECT_LT(r.achieved_mg, 3.0);
}

TEST(ToolSolve, ModelsAndGravityOptionsReachTheSolver) {
  Scratch s;
  const Recovery full = simulate_and_solve(s, {"--seed", "4", "--poses", "15", "--gravity", "9.81"},
                                           {"--model", "full", "--gravity", "9.81"});
  EXPECT_EQ(full.cal.model, Model::kFull);
  EXPECT_DOUBLE_EQ(full.cal.gravity_mps2, 9.81);
  EXPECT_LT(full.achieved_mg, 2.0);

  const ToolRun lat =
      s.run({"solve", "-q", (s / "session.csv").string(), "--latitude", "45", "--height", "0"});
  ASSERT_EQ(lat.exit_code, 0) << lat.err;
  EXPECT_DOUBLE_EQ(io::parse_calibration(lat.out, "stdout").gravity_mps2, wgs84_gravity(45, 0));

  const ToolRun bias_scale =
      s.run({"solve", "-q", "--model", "bias-scale", (s / "session.csv").string()});
  ASSERT_EQ(bias_scale.exit_code, 0) << bias_scale.err;
  const Calibration bs = io::parse_calibration(bias_scale.out, "stdout");
  EXPECT_EQ(bs.model, Model::kBiasScale);
  EXPECT_EQ(bs.matrix(0, 1), 0.0);
}

TEST(ToolSolve, SummaryOnStderrNamesThePriorAndTheNextPose) {
  Scratch s;
  ASSERT_EQ(
      s.run({"simulate", "--seed", "8", "--poses", "4", "-o", (s / "few.csv").string()}).exit_code,
      0);
  const ToolRun r = s.run({"solve", (s / "few.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resting on the datasheet prior"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("next best orientation"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("predicted error"), std::string::npos) << r.err;
  EXPECT_FALSE(io::parse_calibration(r.out, "stdout").prior_dominated.empty());
}

// A carrier that tilts at most 15 degrees (simulate --max-tilt: rest first, every other pose at
// the limit): solve --reachable-tilt states the reachable figures and their 90 % bound, and the
// achieved error over the reachable directions stays below the bound.
TEST(ToolSolve, ReachableTiltStatesTheReachableErrorAndItsBound) {
  Scratch s;
  const Recovery r =
      simulate_and_solve(s, {"--seed", "4", "--poses", "7", "--hold", "10", "--max-tilt", "15"},
                         {"--reachable-tilt", "15", "--truth", (s / "truth.json").string()});
  ASSERT_TRUE(r.cal.reachable.has_value());
  EXPECT_EQ(r.cal.reachable->tilt_deg, 15.0);
  EXPECT_GT(r.cal.reachable->up.z(), 0.999);  // the first hold: lying level
  EXPECT_GE(r.cal.orientations.size(), 6u);   // of 8 poses: random azimuths may merge
  for (const OrientationRecord& o : r.cal.orientations) {
    // The true up of each hold (the raw mean is degrees off: offsets and scales).
    const Eigen::Vector3d up = r.truth.apply(o.mean, NAN).normalized();
    EXPECT_GT(up.z(), std::cos(15.05 * M_PI / 180.0)) << up.transpose();
  }
  const double rms = r.cal.reachable->predicted_rms_error_mg;
  const double bound = r.cal.reachable->predicted_bound_mg;
  EXPECT_GT(bound, 1.3 * rms);
  EXPECT_LT(rms, 0.2 * r.predicted_mg);  // over all directions the priors' share is large
  const double achieved = calib::achieved_rms_error_mg(
      r.cal, r.truth, calib::fibonacci_cap(2000, Eigen::Vector3d::UnitZ(), 15.0), NAN);
  EXPECT_LT(achieved, bound);
  const ToolRun again = s.run({"solve", (s / "session.csv").string(), "--reachable-tilt", "15",
                               "--truth", (s / "truth.json").string()});
  EXPECT_NE(again.err.find(fmt::format("90 % below {:.3f} mg", bound)), std::string::npos)
      << again.err;
  EXPECT_NE(again.err.find("achieved error over the reachable directions"), std::string::npos)
      << again.err;
  EXPECT_EQ(s.run({"simulate", "--max-tilt", "90"}).exit_code, 2);
}

TEST(ToolSolve, ReadsStandardInputAndWritesAFileAtomically) {
  Scratch s;
  ASSERT_EQ(s.run({"simulate", "--seed", "9", "-o", (s / "in.csv").string()}).exit_code, 0);
  const ToolRun r =
      s.run({"solve", "-q", "-", "-o", (s / "cal.json").string()}, (s / "in.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(io::load_calibration(s / "cal.json").sensor.source, "<stdin>");
}

}  // namespace
}  // namespace accelcal::tool::testing
