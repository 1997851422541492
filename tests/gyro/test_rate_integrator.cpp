// The rate integrator (lib/calib/rate_integrator.hpp): exact for a constant rate, second-order
// for a turn whose axis sweeps (coning), and its sensitivity is the derivative it claims to be.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "calib/rate_integrator.hpp"

namespace accelcal::calib {
namespace {

constexpr double kPi = std::numbers::pi;

double rotation_angle_deg(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle() * 180.0 / kPi;
}

TEST(RateIntegrator, ConstantRateIsExact) {
  const Eigen::Vector3d w(0.3, -1.2, 0.7);  // rad/s
  std::vector<double> t;
  std::vector<Eigen::Vector3d> r;
  for (int i = 0; i <= 100; ++i) {
    t.push_back(0.01 * i);
    r.push_back(w);
  }
  const IntegratedRotation out =
      integrate_rates(t, r, 0, 100, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), false);
  const Eigen::Matrix3d truth = Eigen::AngleAxisd(w.norm() * 1.0, w.normalized()).matrix();
  EXPECT_LT(rotation_angle_deg(out.rotation.transpose() * truth), 1e-9);
}

// A 90-degree minimum-jerk turn in 1 s whose axis itself swings by 60 degrees (the hand does
// not turn about a fixed axis): the body rate is sampled at 100 Hz and 1 kHz and integrated;
// the truth is the same motion integrated at 100 kHz.
struct ConingTurn {
  Eigen::Matrix3d attitude(double t) const {
    const double s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);  // 0..1
    const double axis_angle = kPi / 3.0 * s;
    const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.3);
    return Eigen::AngleAxisd(kPi / 2.0 * s, axis.normalized()).matrix();
  }
  // Body rate from R^T dR/dt (central difference at a tiny step).
  Eigen::Vector3d rate(double t) const {
    constexpr double h = 1e-6;
    const Eigen::Matrix3d d =
        attitude(t).transpose() * (attitude(t + h) - attitude(t - h)) / (2.0 * h);
    return {0.5 * (d(2, 1) - d(1, 2)), 0.5 * (d(0, 2) - d(2, 0)), 0.5 * (d(1, 0) - d(0, 1))};
  }
};

TEST(RateIntegrator, AConingTurnIsSecondOrderAndWithinTwoHundredthsOfADegreeAt100Hz) {
  const ConingTurn turn;
  const Eigen::Matrix3d truth = turn.attitude(0.0).transpose() * turn.attitude(1.0);
  std::vector<double> errors;
  for (const int rate_hz : {100, 1000}) {
    std::vector<double> t;
    std::vector<Eigen::Vector3d> r;
    for (int i = 0; i <= rate_hz; ++i) {
      t.push_back(static_cast<double>(i) / rate_hz);
      r.push_back(turn.rate(t.back()));
    }
    const IntegratedRotation out =
        integrate_rates(t, r, 0, static_cast<std::size_t>(rate_hz), Eigen::Matrix3d::Identity(),
                        Eigen::Vector3d::Zero(), false);
    const double err = rotation_angle_deg(out.rotation.transpose() * truth);
    std::printf("coning turn of 90 deg at %d Hz: integration error %.2e deg\n", rate_hz, err);
    EXPECT_LT(err, rate_hz == 100 ? 0.02 : 2e-4) << rate_hz << " Hz";
    EXPECT_GT(rotation_angle_deg(truth), 89.0);
    errors.push_back(err);
  }
  // Second order: ten times the rate, a hundred times less error.
  EXPECT_GT(errors[0] / errors[1], 50.0);
  EXPECT_LT(errors[0] / errors[1], 200.0);
}

TEST(RateIntegrator, SensitivityMatchesFiniteDifferences) {
  const ConingTurn turn;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> r;
  for (int i = 0; i <= 100; ++i) {
    t.push_back(0.01 * i + 0.0003 * (i % 3));                              // uneven steps
    r.push_back(turn.rate(0.01 * i) * 100.0 + Eigen::Vector3d(3, -2, 5));  // in "units"
  }
  Eigen::Matrix3d m;
  m << 0.0102, 0.0003, -0.0002, 0.0001, 0.0098, 0.0004, -0.0003, 0.0002, 0.0101;
  const Eigen::Vector3d bias(3, -2, 5);
  const IntegratedRotation base = integrate_rates(t, r, 0, 100, m, bias, true);
  constexpr double h = 1e-7;
  for (int j = 0; j < 9; ++j) {
    Eigen::Matrix3d mp = m, mm = m;
    mp(j / 3, j % 3) += h;
    mm(j / 3, j % 3) -= h;
    const Eigen::Matrix3d rp = integrate_rates(t, r, 0, 100, mp, bias, false).rotation;
    const Eigen::Matrix3d rm = integrate_rates(t, r, 0, 100, mm, bias, false).rotation;
    // d = log(R^T R(M + h e_j)) / h, as a vector, by central difference
    const Eigen::AngleAxisd ap(base.rotation.transpose() * rp), am(base.rotation.transpose() * rm);
    const Eigen::Vector3d numeric = (ap.angle() * ap.axis() - am.angle() * am.axis()) / (2.0 * h);
    EXPECT_LT((numeric - base.sensitivity.col(j)).norm(), 1e-5 * (1.0 + numeric.norm()))
        << "column " << j << ": numeric " << numeric.transpose() << " analytic "
        << base.sensitivity.col(j).transpose();
  }
}

TEST(RateIntegrator, ExpAndRightJacobianAgreeWithTheirDefinitions) {
  const Eigen::Vector3d phi(0.4, -0.2, 0.9);
  const Eigen::Vector3d d(1e-7, -2e-7, 1.5e-7);
  const Eigen::Matrix3d lhs = so3_exp(phi + d);
  const Eigen::Matrix3d rhs = so3_exp(phi) * so3_exp(so3_right_jacobian(phi) * d);
  EXPECT_LT((lhs - rhs).norm(), 1e-12);
  const Eigen::Matrix3d small = so3_exp(Eigen::Vector3d(1e-9, 0, 0));
  EXPECT_NEAR(small(2, 1), 1e-9, 1e-18);
  EXPECT_LT((so3_exp(phi).transpose() * so3_exp(phi) - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

}  // namespace
}  // namespace accelcal::calib
