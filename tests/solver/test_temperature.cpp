// The temperature model (issue 12 items 1 and 2): a = D(T) M (p - b - c (T - T0)) solved with
// the datasheet drift priors. The simulated MPU6050 (lib/sim: coefficients uniform within the
// datasheet, reference 25 C) is held in 12 random poses per session; every hold is the mean of
// 300 samples with 3.5 mg noise. Figures: docs/performance.md#temperature.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "calib/error_metric.hpp"
#include "calib/model_params.hpp"
#include "calib/next_best.hpp"
#include "calib/solver.hpp"
#include "calib/stored_uncertainty.hpp"
#include "io/calibration_json.hpp"
#include "sim/sensor_model.hpp"
#include "sim_holds.hpp"
#include "temperature_session.hpp"

namespace accelcal::calib {
namespace {

// The ideal least-squares fit of the same 15 parameters (no priors, no robust loss), by
// Gauss-Newton with a numerical Jacobian: independent of the solver's code path.
Calibration least_squares_15(const std::vector<Orientation>& holds, double gravity) {
  double t0 = 0.0;
  for (const auto& h : holds)
    t0 += h.temp_c / static_cast<double>(holds.size());
  ParamVector theta = make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  const std::vector<int> free = free_indices(Model::kFull, true);
  const auto k = static_cast<Eigen::Index>(free.size());
  const auto m = static_cast<Eigen::Index>(holds.size());
  auto residuals = [&](const ParamVector& th) {
    Eigen::VectorXd r(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Orientation& h = holds[static_cast<std::size_t>(i)];
      const double sigma = std::sqrt(h.mean_variance().mean());
      r(i) = ((corrected(th, h.mean, h.temp_c - t0)).norm() - 1.0) / sigma;
    }
    return r;
  };
  for (int it = 0; it < 30; ++it) {
    const Eigen::VectorXd r = residuals(theta);
    Eigen::MatrixXd j(m, k);
    for (Eigen::Index c = 0; c < k; ++c) {
      const int p = free[static_cast<std::size_t>(c)];
      const double h = p >= kGammaIndex ? 1e-7 : 1e-6;
      ParamVector plus = theta, minus = theta;
      plus(p) += h;
      minus(p) -= h;
      j.col(c) = (residuals(plus) - residuals(minus)) / (2.0 * h);
    }
    const Eigen::VectorXd step = (j.transpose() * j).ldlt().solve(-j.transpose() * r);
    for (Eigen::Index c = 0; c < k; ++c)
      theta(free[static_cast<std::size_t>(c)]) += step(c);
    if (step.norm() < 1e-12)
      break;
  }
  Calibration cal = Calibration::nominal(InputUnits::kG, gravity);
  cal.matrix = gravity * n_matrix(theta);
  cal.bias = beta_vector(theta);
  TemperatureModel t;
  t.reference_c = t0;
  t.bias_per_c = gamma_vector(theta);
  t.scale_per_c = k_vector(theta);
  cal.temperature = t;
  return cal;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

const std::vector<std::string> kDriftNames{"bt0", "bt1", "bt2", "st0", "st1", "st2"};

// Two sessions of 12 poses at 20 C and 40 C, one sensor, 20 sensors: the RMS (over sensors) of
// the achieved error over all directions, against the ideal 15-parameter least-squares fit and
// a temperature-blind calibration from the 20 C session.
TEST(Temperature, TwoSessionsAt20And40CarryTheCalibrationFrom10To60C) {
  const std::vector<double> temps{10.0, 20.0, 30.0, 40.0, 50.0, 60.0};
  std::map<double, double> ours, ideal, blind;
  int covered = 0, predictions = 0;
  const int sensors = 20;
  for (int seed = 1; seed <= sensors; ++seed) {
    const Calibration truth = test::temperature_sensor(static_cast<std::uint64_t>(seed));
    std::mt19937_64 rng(static_cast<std::uint64_t>(1000 + seed));
    const std::vector<Orientation> cold = test::temperature_session(truth, 20.0, 12, rng);
    const std::vector<Orientation> warm = test::temperature_session(truth, 40.0, 12, rng);
    std::vector<Orientation> both = cold;
    both.insert(both.end(), warm.begin(), warm.end());

    const SolveResult r = solve(both);
    ASSERT_TRUE(r.accepted) << r.reason;
    const Calibration& cal = r.calibration;
    ASSERT_TRUE(cal.temperature);
    EXPECT_NEAR(cal.temperature->reference_c, 30.0, 1e-9);
    EXPECT_EQ(cal.temperature->min_seen_c, 20.0);
    EXPECT_EQ(cal.temperature->max_seen_c, 40.0);
    EXPECT_EQ(cal.parameter_names.size(), 15u);
    for (const auto& name : kDriftNames)  // two temperatures determine every drift term
      EXPECT_FALSE(contains(cal.prior_dominated, name)) << name << " seed " << seed;

    const Calibration ls = least_squares_15(both, truth.gravity_mps2);
    SolverOptions blind_options;
    blind_options.temperature = TemperatureTerms::kOff;
    const SolveResult b = solve(cold, blind_options);
    ASSERT_TRUE(b.accepted) << b.reason;
    EXPECT_FALSE(b.calibration.temperature);
    for (double t : temps) {
      const double e = achieved_rms_error_mg(cal, truth, t);
      ours[t] += e * e / sensors;
      ideal[t] += std::pow(achieved_rms_error_mg(ls, truth, t), 2) / sensors;
      blind[t] += std::pow(achieved_rms_error_mg(b.calibration, truth, t), 2) / sensors;
      covered += e <= 2.0 * cal.predicted_rms_error_mg(t) ? 1 : 0;
      ++predictions;
    }
  }
  for (double t : temps) {
    std::printf(
        "T %4.0f C: ours %.3f mg, ideal 15-parameter LS %.3f mg (ratio %.2f), "
        "temperature-blind from 20 C %.2f mg\n",
        t, std::sqrt(ours[t]), std::sqrt(ideal[t]), std::sqrt(ours[t] / ideal[t]),
        std::sqrt(blind[t]));
  }
  EXPECT_LE(std::sqrt(ours[30.0]), 0.5);
  for (double t : {10.0, 50.0, 60.0}) {
    EXPECT_LE(std::sqrt(ours[t] / ideal[t]), 1.25) << t << " C";
    EXPECT_LE(std::sqrt(ours[t]), 1.5) << t << " C";
    // The contrast: without the model the error grows with the distance from 20 C.
    EXPECT_GE(std::sqrt(blind[t]), 5.0) << t << " C";
    EXPECT_LE(std::sqrt(blind[t]), 40.0) << t << " C";
    EXPECT_GE(std::sqrt(blind[t] / ours[t]), 5.0) << t << " C";
  }
  // The prediction is honest within a factor 2 nearly everywhere.
  EXPECT_GE(covered, predictions * 9 / 10);
}

// One session at 20 C, used at 45 C: the drift terms rest on the prior, and the predicted error
// at 45 C says so (it covers the achieved one) instead of claiming the 20 C figure.
TEST(Temperature, OneSessionPredictsItsErrorHonestlyAwayFromItsTemperature) {
  int covered = 0;
  const int sensors = 40;
  double sum_pred45 = 0.0, sum_ach45 = 0.0, sum_pred20 = 0.0;
  for (int seed = 1; seed <= sensors; ++seed) {
    const Calibration truth = test::temperature_sensor(static_cast<std::uint64_t>(100 + seed));
    std::mt19937_64 rng(static_cast<std::uint64_t>(2000 + seed));
    const SolveResult r = solve(test::temperature_session(truth, 20.0, 12, rng));
    ASSERT_TRUE(r.accepted) << r.reason;
    const Calibration& cal = r.calibration;
    ASSERT_TRUE(cal.temperature);
    EXPECT_NEAR(cal.temperature->reference_c, 20.0, 1e-9);
    for (const auto& name : kDriftNames)
      EXPECT_TRUE(contains(cal.prior_dominated, name)) << name << " seed " << seed;
    // At the prior mean: no drift.
    EXPECT_LT(cal.temperature->bias_per_c.norm(), 1e-6);
    EXPECT_LT(cal.temperature->scale_per_c.norm(), 1e-6);
    const double pred20 = cal.predicted_rms_error_mg(20.0);
    const double pred45 = cal.predicted_rms_error_mg(45.0);
    EXPECT_NEAR(pred20, cal.quality.predicted_rms_error_mg, 1e-6 * pred20);
    EXPECT_GT(pred45, cal.predicted_rms_error_mg(30.0));
    EXPECT_GT(cal.predicted_rms_error_mg(30.0), pred20);
    EXPECT_NEAR(cal.predicted_rms_error_mg(-5.0), pred45, 0.05 * pred45);  // symmetric
    const double achieved = achieved_rms_error_mg(cal, truth, 45.0);
    covered += achieved <= pred45 ? 1 : 0;
    sum_pred45 += pred45 / sensors;
    sum_ach45 += achieved / sensors;
    sum_pred20 += pred20 / sensors;
  }
  std::printf(
      "one session at 20 C: predicted %.2f mg at 20 C, %.1f mg at 45 C; achieved %.1f mg "
      "at 45 C (means); covered in %d of %d sensors\n",
      sum_pred20, sum_pred45, sum_ach45, covered, sensors);
  EXPECT_GE(covered, sensors * 9 / 10);
  EXPECT_GT(sum_pred45, 10.0 * sum_pred20);
}

// Q(dt) in closed form equals the sphere average of A(u, dt)^T A(u, dt) (exactly when k = 0), and
// the stored quadratic gives the same predicted error as the direct evaluation.
TEST(Temperature, ErrorWeightAndItsQuadraticMatchTheSphereAverage) {
  std::mt19937_64 rng(7);
  const test::Truth t = test::random_mpu6050(rng);
  const ParamVector theta =
      make_theta(t.n, t.b, Eigen::Vector3d(3e-4, -2e-4, 6e-4), Eigen::Vector3d::Zero());
  const double dt = -13.0;
  const std::vector<Eigen::Vector3d> dirs = fibonacci_sphere(4000);
  ParamMatrix avg = ParamMatrix::Zero();
  for (const auto& u : dirs) {
    const auto a = correction_jacobian(theta, u, dt);
    avg += a.transpose() * a / static_cast<double>(dirs.size());
  }
  const ParamMatrix q = error_weight(theta, dt);
  EXPECT_LT((avg - q).cwiseAbs().maxCoeff(), 2e-3 * q.cwiseAbs().maxCoeff());

  const std::vector<int> free = free_indices(Model::kAuto, true);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(15, 15) * 1e-4;
  const Eigen::MatrixXd c = a * a.transpose();
  const auto e = predicted_mse_mg2(theta, free, c);
  for (double d : {-30.0, 0.0, 12.0, 45.0}) {
    const double direct = predicted_rms_error_mg(theta, free, c, d);
    EXPECT_NEAR(std::sqrt(e[0] + e[1] * d + e[2] * d * d), direct, 1e-9 * (1.0 + direct)) << d;
  }
}

// The file keeps what the solver found: the round trip gives the same correction at every
// temperature, the same predicted error curve, and stored_uncertainty rebuilds each hold's
// residual at its own temperature.
TEST(Temperature, TheCalibrationFileRoundTripKeepsTheModel) {
  const Calibration truth = test::temperature_sensor(3);
  std::mt19937_64 rng(3);
  std::vector<Orientation> holds = test::temperature_session(truth, 18.0, 10, rng);
  const auto warm = test::temperature_session(truth, 41.0, 10, rng);
  holds.insert(holds.end(), warm.begin(), warm.end());
  SolveResult r = solve(holds);
  ASSERT_TRUE(r.accepted) << r.reason;
  r.calibration.sensor.kind = "sim";
  const Calibration back =
      io::parse_calibration(io::calibration_to_text(r.calibration), "round trip");
  ASSERT_TRUE(back.temperature);
  const Eigen::Vector3d p(0.3, -0.5, 0.8);
  for (double temp : {0.0, 18.0, 29.5, 41.0, 70.0}) {
    EXPECT_LT((back.apply(p, temp) - r.calibration.apply(p, temp)).norm(), 1e-6) << temp;
    EXPECT_NEAR(back.predicted_rms_error_mg(temp), r.calibration.predicted_rms_error_mg(temp), 1e-3)
        << temp;
  }
  const auto s = stored_uncertainty(back);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->free.size(), 15u);
  EXPECT_NEAR(predicted_rms_error_mg(*s), r.calibration.quality.predicted_rms_error_mg, 1e-3);
  for (const OrientationRecord& o : back.orientations) {
    const HoldFit fit = hold_fit(back, o);
    EXPECT_NEAR(fit.residual_mg, o.residual_mg, 2e-3);
  }
}

// What does not get temperature terms: holds without a temperature (the file stays version 1),
// the temperature-blind option, and plain least squares over too small a span (with a note).
TEST(Temperature, NoTermsWithoutTemperaturesOrWhenTheDataCannotCarryThem) {
  const Calibration truth = test::temperature_sensor(5);
  std::mt19937_64 rng(5);
  std::vector<Orientation> holds = test::temperature_session(truth, 22.0, 16, rng);
  const SolveResult with = solve(holds);
  EXPECT_TRUE(with.calibration.temperature);
  EXPECT_TRUE(with.temperature_note.empty());

  SolverOptions full;
  full.model = Model::kFull;
  const SolveResult ls = solve(holds, full);
  ASSERT_TRUE(ls.accepted) << ls.reason;
  EXPECT_FALSE(ls.calibration.temperature);
  EXPECT_EQ(ls.calibration.parameter_names.size(), 9u);
  EXPECT_NE(ls.temperature_note.find("span 0.0 C"), std::string::npos) << ls.temperature_note;

  std::vector<Orientation> unknown = holds;
  for (auto& o : unknown)
    o.temp_c = std::nan("");
  const SolveResult none = solve(unknown);
  EXPECT_FALSE(none.calibration.temperature);
  EXPECT_EQ(none.calibration.parameter_names.size(), 9u);
  EXPECT_NE(io::calibration_to_text(none.calibration).find("\"version\": 1"), std::string::npos);
  unknown[3].temp_c = 22.0;  // some with, some without: not estimated, and said why
  const SolveResult mixed = solve(unknown);
  EXPECT_FALSE(mixed.calibration.temperature);
  EXPECT_NE(mixed.temperature_note.find("no temperature"), std::string::npos);
}

}  // namespace
}  // namespace accelcal::calib
