// The fast Corrector agrees with Calibration::apply; the cost functor's residual and Jacobian
// agree with the closed forms the covariance and next-best search use.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "calib/corrector.hpp"
#include "calib/cost_functors.hpp"
#include "calib/ellipsoid_fit.hpp"
#include "calib/hold_statistics.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

// Every entry point of `corr` gives Calibration::apply's answer for `c` on random readings.
void expect_matches_apply(const Calibration& c, const Corrector& corr) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> in(100), out(100);
  std::vector<double> inter(300);
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i] = Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (int a = 0; a < 3; ++a)
      inter[3 * i + static_cast<std::size_t>(a)] = in[i](a);
  }
  corr.apply(in, out);
  corr.apply_interleaved(inter.data(), inter.data(), in.size());  // in place
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d expected = c.apply(in[i]);
    EXPECT_LT((out[i] - expected).norm(), 1e-12);
    EXPECT_LT((corr.apply(in[i]) - expected).norm(), 1e-12);
    EXPECT_LT((Eigen::Vector3d(inter[3 * i], inter[3 * i + 1], inter[3 * i + 2]) - expected).norm(),
              1e-12);
  }
}

TEST(Corrector, MatchesCalibrationApplyForTheSolversUpperTriangularMatrix) {
  Calibration c;
  c.matrix << 9.9, 0.1, -0.2, 0.0, 9.7, 0.05, 0.0, 0.0, 9.8;
  c.bias = Eigen::Vector3d(0.03, -0.04, 0.08);
  const Corrector corr(c);
  EXPECT_TRUE(corr.upper_triangular());
  expect_matches_apply(c, corr);
}

// A full M (e.g. the upper-triangular solution turned by a level alignment): the lower
// triangle counts. The old corrector dropped it and was off by the rotation.
TEST(Corrector, MatchesCalibrationApplyForAFullMatrix) {
  Calibration c;
  const Eigen::Matrix3d upper =
      (Eigen::Matrix3d() << 9.9, 0.1, -0.2, 0.0, 9.7, 0.05, 0.0, 0.0, 9.8).finished();
  const double a = 0.3;  // rad about x, then a little about y
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  ry << std::cos(0.1), 0, std::sin(0.1), 0, 1, 0, -std::sin(0.1), 0, std::cos(0.1);
  c.matrix = ry * rx * upper;
  ASSERT_GT(std::abs(c.matrix(2, 1)), 1.0);
  c.bias = Eigen::Vector3d(0.03, -0.04, 0.08);
  const Corrector corr(c);
  EXPECT_FALSE(corr.upper_triangular());
  expect_matches_apply(c, corr);
  EXPECT_TRUE(corr.matrix() == c.matrix);  // kept whole
}

TEST(Corrector, AppliesTemperatureTermsAsCalibrationApplyDoes) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Calibration c;
  c.matrix << 9.9, 0.1, -0.2, 0.0, 9.7, 0.05, 0.0, 0.0, 9.8;
  c.bias = Eigen::Vector3d(0.03, -0.04, 0.08);
  TemperatureModel t;
  t.reference_c = 28.0;
  t.bias_per_c = Eigen::Vector3d(4e-4, -3e-4, 8e-4);
  t.scale_per_c = Eigen::Vector3d(2e-4, -1e-4, 5e-5);
  c.temperature = t;
  const Corrector corr(c);
  EXPECT_TRUE(corr.has_temperature());
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const double temp = 30.0 * u(rng) + 30.0;
    EXPECT_LT((corr.apply(p, temp) - c.apply(p, temp)).norm(), 1e-12);
    // At 10 C from the reference the correction differs by the drift, not by rounding.
    EXPECT_GT((c.apply(p, 38.0) - c.apply(p)).norm(), 1e-3);
  }
  EXPECT_EQ(corr.apply(Eigen::Vector3d(0.1, 0.2, 1.0), std::nan("")),
            corr.apply(Eigen::Vector3d(0.1, 0.2, 1.0)));
  EXPECT_FALSE(Corrector(Calibration{}).has_temperature());
}

// The carrier's frame is folded into the one matrix: R M, no second product per sample.
TEST(Corrector, FoldsTheAlignmentIntoTheOneMatrix) {
  Calibration c;
  c.matrix << 9.9, 0.1, -0.2, 0.0, 9.7, 0.05, 0.0, 0.0, 9.8;
  c.bias = Eigen::Vector3d(0.03, -0.04, 0.08);
  CarrierAlignment a;
  a.rotation = level_rotation(Eigen::Vector3d(0.04, -0.03, 1.0));
  c.alignment = a;
  const Corrector corr(c);
  EXPECT_TRUE(corr.matrix() == a.rotation * c.matrix);
  EXPECT_FALSE(corr.rotates_after_drift());
  expect_matches_apply(c, corr);
  // The level reading comes out straight up.
  const Eigen::Vector3d level_reading =
      c.matrix.inverse() * a.rotation.transpose() * Eigen::Vector3d(0, 0, 9.80665) + c.bias;
  const Eigen::Vector3d up = corr.apply(level_reading);
  EXPECT_NEAR(up.x(), 0.0, 1e-12);
  EXPECT_NEAR(up.y(), 0.0, 1e-12);
  EXPECT_NEAR(up.z(), 9.80665, 1e-12);
  // With temperature terms the drift D(T) sits between R and M: R D(T) M, as Calibration does.
  TemperatureModel t;
  t.reference_c = 28.0;
  t.bias_per_c = Eigen::Vector3d(4e-4, -3e-4, 8e-4);
  t.scale_per_c = Eigen::Vector3d(2e-4, -1e-4, 3e-4);
  c.temperature = t;
  const Corrector warm(c);
  EXPECT_TRUE(warm.rotates_after_drift());
  expect_matches_apply(c, warm);
  for (const double temp : {10.0, 28.0, 60.0}) {
    const Eigen::Vector3d p(0.3, -0.2, 0.95);
    EXPECT_LT((warm.apply(p, temp) - c.apply(p, temp)).norm(), 1e-12) << temp;
  }
}

TEST(NormResidualFunctor, ResidualAndJacobianMatchClosedForm) {
  std::mt19937_64 rng(42);
  const test::Truth t = test::random_mpu6050(rng);
  const Eigen::Vector3d u = test::random_direction(rng);
  const Eigen::Vector3d q = t.reading(u) * 1.001;  // slightly off the sphere
  const double sigma = 2e-4;
  std::unique_ptr<ceres::CostFunction> f(NormResidual::create(q, 0.0, sigma));
  ParamVector theta = t.theta();
  const double* params[] = {theta.data()};
  double residual = 0.0;
  Eigen::Matrix<double, 1, kNumParams, Eigen::RowMajor> jac;
  double* jacs[] = {jac.data()};
  ASSERT_TRUE(f->Evaluate(params, &residual, jacs));
  const Eigen::Vector3d a = t.n * (q - t.b);
  EXPECT_NEAR(residual, (a.norm() - 1.0) / sigma, 1e-9);
  const ParamVector grad = norm_residual_gradient(theta, a.normalized());
  // The closed form takes q - beta = N^-1 u; here q is off the sphere by 0.1 %.
  for (int j = 0; j < kNumParams; ++j)
    EXPECT_NEAR(jac(j) * sigma, grad(j) * (j < kBetaIndex ? a.norm() : 1.0), 1e-9) << j;
}

// At a temperature away from T0 the drift terms enter: the autodiff Jacobian of the functor is
// the closed form (correction_jacobian) for every one of the 15 parameters.
TEST(NormResidualFunctor, DriftTermsMatchTheClosedFormAwayFromTheReference) {
  std::mt19937_64 rng(44);
  const test::Truth t = test::random_mpu6050(rng);
  ParamVector theta = make_theta(t.n, t.b, Eigen::Vector3d(4e-4, -3e-4, 7e-4),
                                 Eigen::Vector3d(1.5e-4, -2e-4, 1e-4));
  const double dt = 17.0;
  const Eigen::Vector3d q = t.reading(test::random_direction(rng)) * 1.001;
  const double sigma = 2e-4;
  std::unique_ptr<ceres::CostFunction> f(NormResidual::create(q, dt, sigma));
  const double* params[] = {theta.data()};
  double residual = 0.0;
  Eigen::Matrix<double, 1, kNumParams, Eigen::RowMajor> jac;
  double* jacs[] = {jac.data()};
  ASSERT_TRUE(f->Evaluate(params, &residual, jacs));
  const Eigen::Vector3d a = corrected(theta, q, dt);
  EXPECT_NEAR(residual, (a.norm() - 1.0) / sigma, 1e-9);
  EXPECT_NEAR(residual * sigma, norm_residual(theta, q, dt), 1e-12);
  const ParamVector grad = norm_residual_gradient(theta, a.normalized(), dt);
  // The closed form is at the unit vector; the N and k columns scale with |a|.
  for (int j = 0; j < kNumParams; ++j) {
    const bool scales = j < kBetaIndex || j >= kKIndex;
    EXPECT_NEAR(jac(j) * sigma, grad(j) * (scales ? a.norm() : 1.0), 1e-9)
        << kParamNames[static_cast<std::size_t>(j)];
    EXPECT_NE(jac(j), 0.0) << kParamNames[static_cast<std::size_t>(j)];
  }
}

TEST(EllipsoidFit, RecoversGeneralAxisAlignedAndSphere) {
  std::mt19937_64 rng(43);
  const test::Truth t = test::random_mpu6050(rng);
  const double scale = 4000.0;
  const Eigen::Vector3d centre(32768.0, 32000.0, 33000.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 12; ++i)
    pts.push_back(t.reading(test::random_direction(rng)) * scale + centre);
  const auto fit = fit_ellipsoid(pts);
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->kind, EllipsoidKind::kGeneral);
  EXPECT_LT((fit->matrix * scale - t.n).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((fit->center - (t.b * scale + centre)).cwiseAbs().maxCoeff(), 1e-6);

  pts.resize(7);
  const auto aligned = fit_ellipsoid(pts);
  ASSERT_TRUE(aligned);
  EXPECT_EQ(aligned->kind, EllipsoidKind::kAxisAligned);
  EXPECT_NEAR(aligned->matrix(0, 1), 0.0, 1e-15);
  pts.resize(4);
  const auto sphere = fit_ellipsoid(pts);
  ASSERT_TRUE(sphere);
  EXPECT_EQ(sphere->kind, EllipsoidKind::kSphere);
  EXPECT_NEAR(sphere->matrix(0, 0) * scale, 1.0, 0.1);
  pts.resize(3);
  EXPECT_FALSE(fit_ellipsoid(pts));
  EXPECT_FALSE(fit_ellipsoid(std::vector<Eigen::Vector3d>(10, centre)));  // constant data
}

}  // namespace
}  // namespace accelcal::calib
