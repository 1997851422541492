// The report's temperature curve (lib/report/report_document.cpp): the zero-g offset b(T) as the
// acceleration it causes, M b(T) in mg, with the 1-sigma band propagated from the stored
// covariance of b and its drift c, checked against the same figures worked out by hand here.
#include <gtest/gtest.h>

#include <cmath>

#include "report/report_document.hpp"

namespace accelcal::report {
namespace {

constexpr double kG = 9.80665;

// A calibration in g with temperature terms: M = g diag(s), offsets b, drifts c, and a
// covariance of (b, c) with a correlation between b0 and c0.
Calibration warm_calibration() {
  Calibration cal;
  cal.input_units = InputUnits::kG;
  cal.gravity_mps2 = kG;
  const Eigen::Vector3d s(1.01, 0.99, 1.0);
  cal.matrix = kG * s.asDiagonal();
  cal.bias = Eigen::Vector3d(0.030, -0.010, 0.050);  // g
  TemperatureModel tm;
  tm.reference_c = 25.0;
  tm.bias_per_c = Eigen::Vector3d(2e-4, -1e-4, 3e-4);  // g per C
  tm.min_seen_c = 22.0;
  tm.max_seen_c = 38.0;
  cal.temperature = tm;
  cal.parameter_names = {"m00", "b0", "b1", "b2", "bt0", "bt1", "bt2"};
  cal.covariance = Eigen::MatrixXd::Zero(7, 7);
  cal.covariance(0, 0) = 1e-8;
  const double var_b[3] = {1e-6, 4e-6, 9e-6};     // g^2
  const double var_c[3] = {1e-10, 4e-10, 9e-10};  // (g/C)^2
  for (int i = 0; i < 3; ++i) {
    cal.covariance(1 + i, 1 + i) = var_b[i];
    cal.covariance(4 + i, 4 + i) = var_c[i];
  }
  cal.covariance(1, 4) = cal.covariance(4, 1) = -5e-9;  // b0 with bt0
  cal.parameter_std = cal.covariance.diagonal().cwiseSqrt();
  OrientationRecord hold;
  hold.mean = Eigen::Vector3d(0.0, 0.0, 1.0);
  hold.samples = 100;
  hold.temp_c = 25.0;
  cal.orientations = {hold};
  cal.quality.predicted_rms_error_mg = 1.0;
  return cal;
}

TEST(ReportTemperature, CurveIsTheOffsetThroughMWithItsPropagatedBand) {
  ReportInputs in;
  in.calibration = warm_calibration();
  in.calibration_source = "warm.json";
  const auto doc = build_report_document(in);
  ASSERT_TRUE(doc.contains("temperature"));
  const auto& curve = doc["temperature"]["curve"];
  // The seen range widened by 10 C each side, every 1 C.
  ASSERT_EQ(curve.size(), 37u);
  EXPECT_DOUBLE_EQ(curve.front()["temp_c"].get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(curve.back()["temp_c"].get<double>(), 48.0);
  const Calibration& cal = in.calibration;
  const Eigen::Vector3d s(1.01, 0.99, 1.0);
  for (const auto& point : curve) {
    const double t = point["temp_c"].get<double>();
    const double dt = t - 25.0;
    for (int i = 0; i < 3; ++i) {
      // M b(T) / g in mg: s_i (b_i + c_i dT) * 1000.
      const double offset = 1000.0 * s[i] * (cal.bias[i] + cal.temperature->bias_per_c[i] * dt);
      EXPECT_NEAR(point["offset_mg"][i].get<double>(), offset, 1e-3 * std::abs(offset)) << t;
      // var(b_i + dT c_i) = var_b + dT^2 var_c + 2 dT cov(b_i, c_i).
      const double var = cal.covariance(1 + i, 1 + i) + dt * dt * cal.covariance(4 + i, 4 + i) +
                         2.0 * dt * cal.covariance(1 + i, 4 + i);
      const double band = 1000.0 * s[i] * std::sqrt(var);
      EXPECT_NEAR(point["std_mg"][i].get<double>(), band, 1e-3 * band) << t << " axis " << i;
    }
  }
  // At T0 the band is b's own; the correlation narrows x's just above T0, and it widens away.
  EXPECT_NEAR(curve[13]["std_mg"][0].get<double>(), 1.01, 1e-3);  // 25 C: 1000 * 1.01 * 1e-3
  EXPECT_LT(curve[14]["std_mg"][0].get<double>(), curve[13]["std_mg"][0].get<double>());
  EXPECT_GT(curve.back()["std_mg"][2].get<double>(), curve[13]["std_mg"][2].get<double>());
  const auto& drift = doc["temperature"]["offset_drift_mg_per_c"];
  EXPECT_NEAR(drift[0].get<double>(), 1000.0 * 1.01 * 2e-4, 1e-12);
  EXPECT_NEAR(drift[1].get<double>(), 1000.0 * 0.99 * -1e-4, 1e-12);
}

TEST(ReportTemperature, NoTemperatureTermsNoCurve) {
  ReportInputs in;
  in.calibration = warm_calibration();
  in.calibration.temperature.reset();
  in.calibration_source = "cold.json";
  EXPECT_FALSE(build_report_document(in).contains("temperature"));
}

// A tilt-limited carrier's figures reach the report: the RMS over the reachable directions and
// its 90 % bound (a file from before the bound has none, and the report leaves it out).
TEST(ReportReachable, StatesTheRmsAndTheBoundWhenTheCalibrationHasThem) {
  ReportInputs in;
  in.calibration = warm_calibration();
  in.calibration_source = "tilt.json";
  ReachableDirections r;
  r.tilt_deg = 15.0;
  r.predicted_rms_error_mg = 2.4;
  r.predicted_bound_mg = 3.8;
  in.calibration.reachable = r;
  const auto doc = build_report_document(in);
  ASSERT_TRUE(doc["calibration"].contains("reachable"));
  EXPECT_DOUBLE_EQ(doc["calibration"]["reachable"]["predicted_rms_error_mg"].get<double>(), 2.4);
  EXPECT_DOUBLE_EQ(doc["calibration"]["reachable"]["predicted_bound_mg"].get<double>(), 3.8);
  in.calibration.reachable->predicted_bound_mg = std::nan("");
  EXPECT_FALSE(
      build_report_document(in)["calibration"]["reachable"].contains("predicted_bound_mg"));
}

}  // namespace
}  // namespace accelcal::report
