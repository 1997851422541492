// Test-only synthesis of solver input: a random MPU6050-like truth within datasheet tolerances,
// random poses, and hold means with the noise of n averaged samples. Also the Cramer-Rao bound
// of the weighted norm residuals at the truth (with or without the prior's information).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "accelcal/orientation.hpp"
#include "calib/error_metric.hpp"
#include "calib/model_params.hpp"
#include "calib/priors.hpp"

namespace accelcal::calib::test {

// Truth in normalised (g) units: a / g = N (p - b).
struct Truth {
  Eigen::Matrix3d n = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  ParamVector theta() const { return make_theta(n, b); }
  Eigen::Vector3d reading(const Eigen::Vector3d& u) const {
    const Eigen::Matrix3d inv = n.inverse();
    return inv * u + b;
  }
};

// +Z tilted by `tilt_deg` toward the azimuth `azimuth_rad` (from +X toward +Y): a pose of a
// carrier resting level that tilts that far.
inline Eigen::Vector3d tilted_up(double tilt_deg, double azimuth_rad) {
  const double t = tilt_deg * std::numbers::pi / 180.0;
  return {std::sin(t) * std::cos(azimuth_rad), std::sin(t) * std::sin(azimuth_rad), std::cos(t)};
}

inline Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// Errors uniform within the datasheet tolerances: +-3 % sensitivity, +-2 % cross-axis on a
// general matrix (turned into the upper-triangular frame by QR), +-50/50/80 mg offsets.
inline Truth random_mpu6050(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d general;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      general(r, c) = r == c ? 1.0 + 0.03 * u(rng) : 0.02 * u(rng);
  }
  // Sensor: p = S u_sensor + b with S = general (reading per g); the correction is S^-1 up to a
  // rotation; R S^-1 upper triangular with positive diagonal is the model's frame.
  const Eigen::Matrix3d inv = general.inverse();
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(inv);
  Eigen::Matrix3d upper = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int r = 0; r < 3; ++r) {
    if (upper(r, r) < 0.0)
      upper.row(r) *= -1.0;
  }
  Truth t;
  t.n = upper;
  t.b = Eigen::Vector3d(0.050 * u(rng), 0.050 * u(rng), 0.080 * u(rng));
  return t;
}

struct HoldNoise {
  double sigma_g = 0.0035;    // per-sample noise (3.5 mg at 100 Hz)
  std::size_t samples = 300;  // 3 s holds
};

// A hold at direction u: the mean of `samples` noisy readings, its sample variance drawn as the
// estimate it would be (chi-square with n-1 degrees of freedom).
inline Orientation make_hold(const Truth& t, const Eigen::Vector3d& u, const HoldNoise& noise,
                             std::mt19937_64& rng, double scale = 1.0,
                             const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::normal_distribution<double> g(0.0, 1.0);
  const double n = static_cast<double>(noise.samples);
  std::chi_squared_distribution<double> chi(n - 1.0);
  Orientation o;
  const Eigen::Vector3d p = t.reading(u);
  for (int a = 0; a < 3; ++a) {
    o.mean(a) = p(a) + noise.sigma_g / std::sqrt(n) * g(rng);
    o.variance(a) = noise.sigma_g * noise.sigma_g * chi(rng) / (n - 1.0);
  }
  o.mean = o.mean * scale + offset;
  o.variance *= scale * scale;
  o.samples = noise.samples;
  o.segments = 1;
  return o;
}

// A tilt-limited carrier's session: a hold lying level (+Z up), then `tilted` holds tilted by
// `tilt_deg` at evenly spaced azimuths, turned by `phase` of a step.
inline std::vector<Orientation> rest_and_tilted_holds(const Truth& t, int tilted, double tilt_deg,
                                                      double phase, std::mt19937_64& rng) {
  std::vector<Orientation> holds{make_hold(t, Eigen::Vector3d::UnitZ(), {}, rng)};
  for (int i = 0; i < tilted; ++i)
    holds.push_back(
        make_hold(t, tilted_up(tilt_deg, 2.0 * std::numbers::pi * (i + phase) / tilted), {}, rng));
  return holds;
}

// Fisher information of the weighted norm residuals at the truth (free parameters of `model`),
// plus the prior's information when `prior` is given.
inline Eigen::MatrixXd fisher_information(const Truth& t, const std::vector<Eigen::Vector3d>& dirs,
                                          const HoldNoise& noise, Model model,
                                          const PriorTerms* prior) {
  const std::vector<int> free = free_indices(model);
  const auto k = static_cast<Eigen::Index>(free.size());
  const ParamVector theta = t.theta();
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(k, k);
  const double var = noise.sigma_g * noise.sigma_g / static_cast<double>(noise.samples);
  for (const auto& u : dirs) {
    const ParamVector grad = norm_residual_gradient(theta, u);
    const double s2 = (t.n.transpose() * u).squaredNorm() * var;
    Eigen::VectorXd j(k);
    for (Eigen::Index i = 0; i < k; ++i)
      j(i) = grad(free[static_cast<std::size_t>(i)]);
    f += j * j.transpose() / s2;
  }
  if (prior) {
    for (Eigen::Index i = 0; i < k; ++i)
      f(i, i) += std::pow(prior->inv_std(free[static_cast<std::size_t>(i)]), 2);
  }
  return f;
}

// The truth as the calibration (g input units) that corrects it exactly, for error_metric.hpp.
inline Calibration as_calibration(const Truth& t, double gravity_mps2) {
  Calibration truth = Calibration::nominal(InputUnits::kG, gravity_mps2);
  truth.matrix = gravity_mps2 * t.n;
  truth.bias = t.b;
  return truth;
}

// Mean squared error (g^2) over the sphere of a calibration (M in m/s^2 per g-unit, b in g):
// the square of calib::achieved_rms_error_mg, the measure the solver's prediction also uses.
inline double sphere_mse(const Truth& t, const Eigen::Matrix3d& m, const Eigen::Vector3d& b,
                         double gravity_mps2) {
  const Calibration truth = as_calibration(t, gravity_mps2);
  Calibration solved = truth;
  solved.matrix = m;
  solved.bias = b;
  const double rms_g = achieved_rms_error_mg(solved, truth) / 1000.0;
  return rms_g * rms_g;
}

}  // namespace accelcal::calib::test
