// Recovery of known truths: `accelcal simulate` writes a session and its true calibration,
// `accelcal solve` must find that calibration within (a small multiple of) its own predicted
// error.
#include <gtest/gtest.h>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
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
