// The auto model's priors: they carry what the data cannot determine, and leave alone what it
// can (a real chip's 112 mg Z offset is outside the datasheet's 80 mg).
#include <gtest/gtest.h>

#include <random>

#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

std::vector<Orientation> random_holds(const test::Truth& t, int n, std::mt19937_64& rng) {
  std::vector<Orientation> out;
  for (int i = 0; i < n; ++i)
    out.push_back(test::make_hold(t, test::random_direction(rng), {}, rng));
  return out;
}

int index_of(const Calibration& c, const std::string& name) {
  const auto it = std::find(c.parameter_names.begin(), c.parameter_names.end(), name);
  return it == c.parameter_names.end() ? -1 : static_cast<int>(it - c.parameter_names.begin());
}

TEST(Priors, ThreePosesRestOnThePriorFortyDoNot) {
  std::mt19937_64 rng(31);
  const test::Truth t = test::random_mpu6050(rng);
  SolveResult r = solve(random_holds(t, 3, rng));
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.calibration.prior_dominated.size(), 3u);
  EXPECT_LT(r.calibration.quality.predicted_rms_error_mg, 150.0);
  r = solve(random_holds(t, 40, rng));
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.calibration.prior_dominated.empty());
}

TEST(Priors, DoNotPullAnOffsetTheDataDetermine) {
  std::mt19937_64 rng(32);
  test::Truth t = test::random_mpu6050(rng);
  t.b.z() = 0.112;  // 1.4 tolerances: a real MPU6050's Z offset
  const auto holds = random_holds(t, 24, rng);
  SolverOptions full;
  full.model = Model::kFull;
  const SolveResult rf = solve(holds, full);
  const SolveResult ra = solve(holds);
  ASSERT_TRUE(rf.accepted && ra.accepted) << rf.reason << ra.reason;
  const int bz = index_of(ra.calibration, "b2");
  ASSERT_GE(bz, 0);
  const double std_full = rf.calibration.parameter_std(bz);
  EXPECT_LT(std::abs(ra.calibration.bias.z() - rf.calibration.bias.z()), 0.05 * std_full);
  EXPECT_NEAR(ra.calibration.bias.z(), 0.112, 4.0 * std_full);
  // The prior narrows nothing the data already know: posterior std as without it.
  EXPECT_NEAR(ra.calibration.parameter_std(bz), std_full, 0.01 * std_full);
}

TEST(Priors, WiderPriorWidensWhatRestsOnIt) {
  std::mt19937_64 rng(33);
  const test::Truth t = test::random_mpu6050(rng);
  const auto holds = random_holds(t, 4, rng);
  SolverOptions narrow, wide;
  wide.priors.sigma_per_tolerance = 3.0;
  const SolveResult rn = solve(holds, narrow);
  const SolveResult rw = solve(holds, wide);
  const int m01 = index_of(rn.calibration, "m01");
  ASSERT_GE(m01, 0);
  EXPECT_GT(rw.calibration.parameter_std(m01), 2.0 * rn.calibration.parameter_std(m01));
}

TEST(Priors, RawUnitsHaveNoOffsetPrior) {
  std::mt19937_64 rng(34);
  const test::Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> holds;
  for (int i = 0; i < 5; ++i)
    holds.push_back(test::make_hold(t, test::random_direction(rng), {}, rng, 4000.0,
                                    Eigen::Vector3d::Constant(32768.0)));
  SolverOptions o;
  o.units = InputUnits::kRaw;
  const SolveResult r = solve(holds, o);
  const auto& pd = r.calibration.prior_dominated;
  for (const char* name : {"b0", "b1", "b2"})
    EXPECT_EQ(std::find(pd.begin(), pd.end(), name), pd.end()) << name;
}

}  // namespace
}  // namespace accelcal::calib
