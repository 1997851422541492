// Model selection of `auto` (docs/solver.md#model-selection): on weak data without cross-axis
// terms it keeps the 6-term form, on data with real cross-axis terms the 9-term form, and its
// leave-one-hold-out error is never much worse than the better of the 6- and 9-term
// least-squares fits (issue 13's target: 1.2x, no fold that fails to solve), on simulated sets
// and on the xsens recording (skipped where ../shared/data/xsens is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "calib/solver.hpp"
#include "io/calibration_json.hpp"
#include "sim_holds.hpp"
#include "xsens/xsens_recording.hpp"

namespace accelcal::calib {
namespace {

// The check of the issue: each hold left out in turn, the rest solved with `options`, the
// left-out hold's |a| - g (mg of g) under that calibration; RMS over the holds.
struct Folds {
  double rms_mg = 0.0;
  int failed = 0;  // folds whose solve was not accepted
};

Folds leave_one_hold_out(const std::vector<Orientation>& holds, SolverOptions o) {
  o.next_best_candidates = 0;
  Folds f;
  double ss = 0.0;
  for (std::size_t i = 0; i < holds.size(); ++i) {
    std::vector<Orientation> rest = holds;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
    const SolveResult r = solve(rest, o);
    if (!r.accepted) {
      ++f.failed;
      continue;
    }
    const double e = r.calibration.apply(holds[i].mean).norm() / o.gravity_mps2 - 1.0;
    ss += 1e6 * e * e;
  }
  f.rms_mg = std::sqrt(ss / static_cast<double>(holds.size() - static_cast<std::size_t>(f.failed)));
  return f;
}

SolverOptions with_model(SolverOptions o, Model m) {
  o.model = m;
  return o;
}

// auto against the better of bias-scale and full; returns auto's ratio.
double check_against_least_squares(const std::vector<Orientation>& holds, const SolverOptions& o,
                                   const char* label) {
  const Folds six = leave_one_hold_out(holds, with_model(o, Model::kBiasScale));
  const Folds nine = leave_one_hold_out(holds, with_model(o, Model::kFull));
  const Folds ours = leave_one_hold_out(holds, with_model(o, Model::kAuto));
  const double best = std::min(six.rms_mg, nine.rms_mg);
  std::printf(
      "%s: %zu holds, leave-one-hold-out RMS |a|-g: auto %.4f mg, 6-term LS %.4f mg, "
      "9-term LS %.4f mg (ratio to the better %.3f)\n",
      label, holds.size(), ours.rms_mg, six.rms_mg, nine.rms_mg, ours.rms_mg / best);
  EXPECT_EQ(ours.failed, 0) << label;
  EXPECT_LE(ours.rms_mg, 1.2 * best) << label;
  return ours.rms_mg / best;
}

// Short holds (1-3 s at 100 Hz), 14 distinct directions clustered around 4 centres (each within
// 35 degrees of its centre, at least 12 degrees from every other), a chip without cross-axis
// terms, and a little error the model does not describe (0.4 mg per hold, as real holds show:
// a hand's residual motion, a settling mount).
std::vector<Orientation> weak_holds(std::mt19937_64& rng, bool cross_axis) {
  test::Truth t = test::random_mpu6050(rng);
  if (!cross_axis) {
    t.n = Eigen::Matrix3d(t.n.diagonal().asDiagonal());
  } else {
    t.n(0, 1) = 0.015;
    t.n(0, 2) = -0.012;
    t.n(1, 2) = 0.018;
  }
  std::vector<Eigen::Vector3d> centres;
  for (int c = 0; c < 4; ++c)
    centres.push_back(test::random_direction(rng));
  std::vector<Eigen::Vector3d> dirs;
  std::uniform_int_distribution<int> pick(0, 3);
  std::uniform_int_distribution<std::size_t> samples(100, 300);
  std::normal_distribution<double> extra(0.0, 0.0004);
  const double min_cos = std::cos(12.0 * std::numbers::pi / 180.0),
               max_cos = std::cos(35.0 * std::numbers::pi / 180.0);
  while (dirs.size() < 14) {
    const Eigen::Vector3d c = centres[static_cast<std::size_t>(pick(rng))];
    const Eigen::Vector3d u = test::random_direction(rng);
    if (u.dot(c) < max_cos)
      continue;
    bool far = true;
    for (const auto& d : dirs)
      far = far && d.dot(u) < min_cos;
    if (far)
      dirs.push_back(u);
  }
  std::vector<Orientation> holds;
  for (const auto& u : dirs) {
    test::HoldNoise noise;
    noise.samples = samples(rng);
    Orientation o = test::make_hold(t, u, noise, rng);
    o.mean += Eigen::Vector3d(extra(rng), extra(rng), extra(rng));
    holds.push_back(o);
  }
  return holds;
}

// Well spread 3 s holds of a chip with cross-axis terms of 1.2-1.8 %.
std::vector<Orientation> strong_cross_axis_holds(std::mt19937_64& rng, int n) {
  test::Truth t = test::random_mpu6050(rng);
  t.n(0, 1) = 0.015;
  t.n(0, 2) = -0.012;
  t.n(1, 2) = 0.018;
  std::vector<Orientation> holds;
  for (int i = 0; i < n; ++i)
    holds.push_back(test::make_hold(t, test::random_direction(rng), {}, rng));
  return holds;
}

TEST(ModelSelection, WeakClusteredHoldsKeepTheSixTermForm) {
  int six = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Orientation> holds = weak_holds(rng, false);
    const SolveResult r = solve(holds);
    ASSERT_TRUE(r.accepted) << r.reason;
    ASSERT_TRUE(r.calibration.model_selection);
    const ModelSelection& m = *r.calibration.model_selection;
    // One fold per group of neighbouring directions (4 clusters of 30 degrees or more).
    EXPECT_GE(m.folds, 4u);
    EXPECT_LT(m.folds, holds.size());
    EXPECT_TRUE(std::isfinite(m.loo_rms_mg_6) && std::isfinite(m.loo_rms_mg_9));
    six += m.kept == Model::kBiasScale ? 1 : 0;
    if (m.kept == Model::kBiasScale) {
      // The 6-term estimate: no cross-axis terms; their uncertainty is still in the covariance
      // (the 9-term posterior at that estimate), so the predicted error stays honest.
      EXPECT_EQ(r.calibration.matrix(0, 1), 0.0);
      EXPECT_EQ(r.calibration.matrix(0, 2), 0.0);
      EXPECT_EQ(r.calibration.matrix(1, 2), 0.0);
      EXPECT_EQ(r.calibration.parameter_names.size(), 9u);
    }
    check_against_least_squares(holds, SolverOptions{}, "weak clustered");
  }
  EXPECT_GE(six, 5) << "the 6-term form kept on " << six << " of 6 weak sets";
}

// On weak data auto must not do worse than the simpler model would have: on every short
// clustered set the kept form's leave-one-direction-out error is at most the 6-term form's (the
// rule), and auto's leave-one-hold-out error is at most the plain 6-term fit's, up to the
// issue's margin; the folds where auto kept the 9 terms are counted and printed.
TEST(ModelSelection, ShortClusteredHoldsNeverWorseThanTheSixTermForm) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Orientation> holds = weak_holds(rng, false);
    const SolveResult all = solve(holds);
    ASSERT_TRUE(all.calibration.model_selection);
    const ModelSelection& m = *all.calibration.model_selection;
    const double kept_loo = m.kept == Model::kFull ? m.loo_rms_mg_9 : m.loo_rms_mg_6;
    EXPECT_LE(kept_loo, m.loo_rms_mg_6) << "seed " << seed << ": " << m.reason;
    // The check, fold by fold: which form auto kept without the hold it then predicts.
    SolverOptions o;
    o.next_best_candidates = 0;
    int nine_folds = 0;
    double ss_auto = 0.0, ss_six = 0.0;
    for (std::size_t i = 0; i < holds.size(); ++i) {
      std::vector<Orientation> rest = holds;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
      const SolveResult a = solve(rest, o);
      const SolveResult six = solve(rest, with_model(o, Model::kBiasScale));
      ASSERT_TRUE(a.accepted && six.accepted) << "seed " << seed << ", fold " << i;
      nine_folds += a.calibration.model_selection->kept == Model::kFull ? 1 : 0;
      const double ea = a.calibration.apply(holds[i].mean).norm() / o.gravity_mps2 - 1.0;
      const double es = six.calibration.apply(holds[i].mean).norm() / o.gravity_mps2 - 1.0;
      ss_auto += 1e6 * ea * ea;
      ss_six += 1e6 * es * es;
    }
    const double n = static_cast<double>(holds.size());
    const double rms_auto = std::sqrt(ss_auto / n), rms_six = std::sqrt(ss_six / n);
    std::printf(
        "weak seed %llu: kept %s (LOO by direction %.3f mg 9 terms, %.3f mg 6 terms); held out: "
        "auto %.4f mg (9 terms kept in %d of %zu folds), 6-term LS %.4f mg, ratio %.3f\n",
        static_cast<unsigned long long>(seed), to_string(m.kept), m.loo_rms_mg_9, m.loo_rms_mg_6,
        rms_auto, nine_folds, holds.size(), rms_six, rms_auto / rms_six);
    EXPECT_LE(rms_auto, 1.2 * rms_six) << "seed " << seed;
  }
}

TEST(ModelSelection, RealCrossAxisTermsKeepTheNineTermForm) {
  for (std::uint64_t seed = 11; seed <= 14; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Orientation> holds = strong_cross_axis_holds(rng, 24);
    const SolveResult r = solve(holds);
    ASSERT_TRUE(r.accepted) << r.reason;
    ASSERT_TRUE(r.calibration.model_selection);
    const ModelSelection& m = *r.calibration.model_selection;
    EXPECT_EQ(m.kept, Model::kFull) << m.reason;
    EXPECT_LT(m.loo_rms_mg_9, 0.95 * m.loo_rms_mg_6) << m.reason;
    EXPECT_NEAR(r.calibration.matrix(1, 2) / r.calibration.matrix(1, 1), 0.018, 0.003);
  }
}

TEST(ModelSelection, FewDistinctOrientationsLeaveItToThePriors) {
  std::mt19937_64 rng(3);
  const test::Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> holds;
  for (int a = 0; a < 3; ++a) {
    for (double s : {1.0, -1.0})
      holds.push_back(test::make_hold(t, s * Eigen::Vector3d::Unit(a), {}, rng));
  }
  const SolveResult r = solve(holds);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(r.calibration.model_selection);
  EXPECT_EQ(r.calibration.model_selection->kept, Model::kFull);
  EXPECT_EQ(r.calibration.model_selection->folds, 0u);
  EXPECT_NE(r.calibration.model_selection->reason.find("fewer than 9"), std::string::npos)
      << r.calibration.model_selection->reason;
  EXPECT_EQ(r.calibration.parameter_names.size(), 9u);
}

TEST(ModelSelection, WithTemperatureTermsTheFileSaysTheSelectionWasSkipped) {
  std::mt19937_64 rng(7);
  std::vector<Orientation> holds = strong_cross_axis_holds(rng, 12);
  for (std::size_t i = 0; i < holds.size(); ++i)
    holds[i].temp_c = 15.0 + 2.0 * static_cast<double>(i);  // 15 to 37 C
  const SolveResult r = solve(holds);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(r.calibration.temperature);
  ASSERT_TRUE(r.calibration.model_selection);
  EXPECT_EQ(r.calibration.model_selection->kept, Model::kFull);
  EXPECT_EQ(r.calibration.model_selection->folds, 0u);
  EXPECT_NE(r.calibration.model_selection->reason.find("temperature"), std::string::npos)
      << r.calibration.model_selection->reason;
}

TEST(ModelSelection, AForcedModelIsNotSelected) {
  std::mt19937_64 rng(5);
  const std::vector<Orientation> holds = strong_cross_axis_holds(rng, 12);
  SolverOptions o;
  o.model = Model::kBiasScale;
  const SolveResult r = solve(holds, o);
  EXPECT_FALSE(r.calibration.model_selection);
  EXPECT_EQ(r.calibration.parameter_names.size(), 6u);
}

TEST(ModelSelection, TheChoiceRoundTripsThroughTheFile) {
  std::mt19937_64 rng(2);
  const SolveResult r = solve(weak_holds(rng, false));
  ASSERT_TRUE(r.calibration.model_selection);
  const Calibration back =
      io::calibration_from_json(io::calibration_to_json(r.calibration), "round-trip");
  ASSERT_TRUE(back.model_selection);
  EXPECT_EQ(back.model_selection->kept, r.calibration.model_selection->kept);
  EXPECT_EQ(back.model_selection->folds, r.calibration.model_selection->folds);
  EXPECT_DOUBLE_EQ(back.model_selection->loo_rms_mg_6, r.calibration.model_selection->loo_rms_mg_6);
  EXPECT_DOUBLE_EQ(back.model_selection->loo_rms_mg_9, r.calibration.model_selection->loo_rms_mg_9);
  EXPECT_EQ(back.model_selection->reason, r.calibration.model_selection->reason);
}

TEST(ModelSelection, XsensWithinTheTargetOfTheBetterLeastSquaresFit) {
  const std::vector<Sample> samples = accelcal::test::load_xsens_columns("xsens_acc.mat");
  if (samples.empty())
    GTEST_SKIP() << "no xsens data under " << ACCELCAL_SHARED_DATA_DIR;
  const std::vector<Orientation> holds =
      accelcal::test::one_orientation_per_hold(accelcal::test::detect_holds(samples));
  SolverOptions o;
  o.units = InputUnits::kRaw;
  o.gravity_mps2 = accelcal::test::kXsensGravity;
  const SolveResult r = solve(holds, o);
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(r.calibration.model_selection);
  std::printf("xsens: kept %s: %s\n", to_string(r.calibration.model_selection->kept),
              r.calibration.model_selection->reason.c_str());
  check_against_least_squares(holds, o, "xsens");
}

}  // namespace
}  // namespace accelcal::calib
