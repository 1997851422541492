#include "calib/gyro_calibration.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "accelcal/error.hpp"
#include "calib/lm_options.hpp"
#include "calib/rate_integrator.hpp"

namespace accelcal::calib {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kMatrixParams = 9;
// MPU6050 gyro sensitivity per FS_SEL (datasheet): counts per deg/s.
constexpr std::array<std::pair<int, double>, 4> kCountsPerDps{
    {{250, 131.0}, {500, 65.5}, {1000, 32.8}, {2000, 16.4}}};

using MatrixParams = Eigen::Matrix<double, kMatrixParams, 1>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

Eigen::Matrix3d matrix_of(const double* n, double scale) {
  Eigen::Matrix3d m;
  m << n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], n[8];
  return scale * m;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// A still hold's zero-rate reading: mean and per-sample variance of its rate samples.
struct HoldRate {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
  std::size_t count = 0;
};

HoldRate hold_rate(std::span<const Eigen::Vector3d> rates, const GyroHold& h) {
  HoldRate out;
  out.count = h.last - h.first + 1;
  const Eigen::Vector3d origin = rates[h.first];  // shifted sums: raw counts keep their digits
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (std::size_t i = h.first; i <= h.last; ++i) {
    const Eigen::Vector3d d = rates[i] - origin;
    sum += d;
    sum2 += d.cwiseProduct(d);
  }
  const double n = static_cast<double>(out.count);
  const Eigen::Vector3d mean_d = sum / n;
  out.mean = origin + mean_d;
  if (out.count > 1)
    out.variance = (sum2 - n * mean_d.cwiseProduct(mean_d)) / (n - 1.0);
  return out;
}

// The motion between two holds: its predicted-vs-measured direction residual, weighted by the
// noise of both gravity directions and of the integrated rate. Jacobian analytic (one forward
// pass, rate_integrator.hpp): an autodiff Jet of 9 through ~400 rotations per pair would cost
// ~10x more and the solve has to fit in tens of milliseconds.
class PairCost final : public ceres::SizedCostFunction<3, kMatrixParams> {
 public:
  PairCost(std::span<const double> t, std::span<const Eigen::Vector3d> rates, std::size_t first,
           std::size_t last, const Eigen::Vector3d& up_from, const Eigen::Vector3d& up_to,
           const Eigen::Vector3d& bias, double scale, double sigma)
      : t_(t),
        rates_(rates),
        first_(first),
        last_(last),
        up_from_(up_from),
        up_to_(up_to),
        bias_(bias),
        scale_(scale),
        inv_sigma_(1.0 / sigma) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Matrix3d m = matrix_of(parameters[0], scale_);
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    const IntegratedRotation rot = integrate_rates(t_, rates_, first_, last_, m, bias_, want_j);
    const Eigen::Vector3d predicted = rot.rotation.transpose() * up_from_;
    Eigen::Map<Eigen::Vector3d> e(residuals);
    e = (predicted - up_to_) * inv_sigma_;
    if (want_j) {
      // predicted(R Exp(d)) = predicted + [predicted]x d; d = sensitivity vec(dM), dM = s dN.
      Eigen::Map<Eigen::Matrix<double, 3, kMatrixParams, Eigen::RowMajor>> j(jacobians[0]);
      j = skew(predicted) * rot.sensitivity * (scale_ * inv_sigma_);
    }
    return true;
  }

 private:
  std::span<const double> t_;
  std::span<const Eigen::Vector3d> rates_;
  std::size_t first_, last_;
  Eigen::Vector3d up_from_, up_to_, bias_;
  double scale_;
  double inv_sigma_;
};

// Gaussian prior on the normalised matrix N (M = scale N): (n_j - mean_j) / std_j.
struct MatrixPrior {
  MatrixParams mean;
  MatrixParams inv_std;  // 0: no prior on that entry

  template <typename T>
  bool operator()(const T* n, T* residual) const {
    for (int j = 0; j < kMatrixParams; ++j)
      residual[j] = (n[j] - T(mean(j))) * inv_std(j);
    return true;
  }
};

struct Pair {
  std::size_t from = 0, to = 0;  // hold indices
  double sigma = 1.0;            // of each residual component (unit vectors: radians)
  bool rejected = false;
  std::string reason;
};

double median_dt(std::span<const double> t) {
  std::vector<double> dt;
  const std::size_t step = std::max<std::size_t>(1, t.size() / 4000);
  for (std::size_t i = step; i < t.size(); i += step)
    dt.push_back(t[i] - t[i - step]);
  if (dt.empty())
    return 0.0;
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2] / static_cast<double>(step);
}

double largest_gap(std::span<const double> t, std::size_t first, std::size_t last) {
  double gap = 0.0;
  for (std::size_t i = first; i < last; ++i)
    gap = std::max(gap, t[i + 1] - t[i]);
  return gap;
}

struct Fit {
  MatrixParams n;
  ceres::Solver::Summary summary;
};

Fit fit_matrix(const MatrixParams& start, const std::vector<Pair>& pairs,
               std::span<const GyroHold> holds, std::span<const double> t,
               std::span<const Eigen::Vector3d> rates, const Eigen::Vector3d& bias, double scale,
               const MatrixPrior& prior, const GyroSolverOptions& o) {
  Fit fit{start, {}};
  ceres::Problem problem;
  for (const Pair& p : pairs) {
    if (p.rejected)
      continue;
    problem.AddResidualBlock(new PairCost(t, rates, holds[p.from].last, holds[p.to].first,
                                          holds[p.from].up, holds[p.to].up, bias, scale, p.sigma),
                             nullptr, fit.n.data());
  }
  if (prior.inv_std.squaredNorm() > 0.0) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<MatrixPrior, kMatrixParams, kMatrixParams>(
            new MatrixPrior(prior)),
        nullptr, fit.n.data());
  }
  const ceres::Solver::Options so = levenberg_marquardt_options(o.max_iterations);
  ceres::Solve(so, &problem, &fit.summary);
  return fit;
}

// Sum of squared weighted residuals of the accepted pairs for M = scale * I (no Jacobians).
double isotropic_cost(double scale, const std::vector<Pair>& pairs, std::span<const GyroHold> holds,
                      std::span<const double> t, std::span<const Eigen::Vector3d> rates,
                      const Eigen::Vector3d& bias) {
  double cost = 0.0;
  for (const Pair& p : pairs) {
    if (p.rejected)
      continue;
    const IntegratedRotation r = integrate_rates(t, rates, holds[p.from].last, holds[p.to].first,
                                                 scale * Eigen::Matrix3d::Identity(), bias, false);
    cost += ((r.rotation.transpose() * holds[p.from].up - holds[p.to].up) / p.sigma).squaredNorm();
  }
  return cost;
}

// Raw units: no nominal scale. The angle between two holds' gravity directions is at most the
// angle turned, which is at most scale * integral |r - b| dt; so the largest ratio over the
// pairs is a lower bound on the scale, and a coarse log grid above it finds the basin of the
// least-squares minimum for LM.
double find_raw_scale(const std::vector<Pair>& pairs, std::span<const GyroHold> holds,
                      std::span<const double> t, std::span<const Eigen::Vector3d> rates,
                      const Eigen::Vector3d& bias) {
  double lower = 0.0;
  for (const Pair& p : pairs) {
    if (p.rejected)
      continue;
    const double turned_deg = angle_deg(holds[p.from].up, holds[p.to].up);
    if (turned_deg < 10.0)
      continue;  // a small angle bounds nothing usefully
    double travel = 0.0;
    for (std::size_t i = holds[p.from].last; i < holds[p.to].first; ++i)
      travel += ((0.5 * (rates[i] + rates[i + 1]) - bias).norm()) * (t[i + 1] - t[i]);
    if (travel > 0.0)
      lower = std::max(lower, turned_deg * kDeg / travel);
  }
  if (lower <= 0.0)
    return 0.0;
  constexpr int kSteps = 6;  // 1 to 3 times the bound, 20 % apart: LM converges from there
  constexpr double kSpan = 3.0;
  double best = lower, best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kSteps; ++k) {
    const double s = lower * std::pow(kSpan, static_cast<double>(k) / kSteps);
    const double c = isotropic_cost(s, pairs, holds, t, rates, bias);
    if (c < best_cost) {
      best_cost = c;
      best = s;
    }
  }
  return best;
}

void validate(std::span<const double> t, std::span<const Eigen::Vector3d> rates,
              std::span<const GyroHold> holds, const GyroSolverOptions& o) {
  const std::string where = "solve_gyro";
  if (t.size() != rates.size())
    throw Error(where, fmt::format("{} time stamps for {} rate samples", t.size(), rates.size()));
  if (o.units == GyroUnits::kCounts && nominal_gyro_scale(o.units, o.range_dps) == 0.0)
    throw Error(where, fmt::format("GyroSolverOptions.range_dps {}: must be 250, 500, 1000 or "
                                   "2000",
                                   o.range_dps));
  if (!(o.sigma_per_tolerance >= 1.0))
    throw Error(where, "GyroSolverOptions.sigma_per_tolerance must be >= 1");
  for (std::size_t k = 0; k < holds.size(); ++k) {
    const GyroHold& h = holds[k];
    if (h.first > h.last || h.last >= rates.size())
      throw Error(where, fmt::format("hold {}: samples {}..{} outside the stream of {}", k, h.first,
                                     h.last, rates.size()));
    if (k > 0 && h.first < holds[k - 1].last)
      throw Error(where, fmt::format("hold {} starts before hold {} ends", k, k - 1));
  }
}

}  // namespace

double nominal_gyro_scale(GyroUnits units, int range_dps) {
  switch (units) {
    case GyroUnits::kRadPerS:
      return 1.0;
    case GyroUnits::kDegPerS:
      return kDeg;
    case GyroUnits::kCounts:
      for (const auto& [range, counts] : kCountsPerDps) {
        if (range == range_dps)
          return kDeg / counts;
      }
      return 0.0;
    case GyroUnits::kRaw:
      return 0.0;
  }
  return 0.0;
}

GyroHold make_gyro_hold(std::span<const Sample> acc, std::size_t first, std::size_t last,
                        const Calibration& acc_cal) {
  if (first > last || last >= acc.size())
    throw Error("make_gyro_hold",
                fmt::format("samples {}..{} outside the stream of {}", first, last, acc.size()));
  const Eigen::Vector3d origin = acc[first].v;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double temp_sum = 0.0;
  std::size_t temps = 0;
  for (std::size_t i = first; i <= last; ++i) {
    const Eigen::Vector3d d = acc[i].v - origin;
    sum += d;
    sum2 += d.cwiseProduct(d);
    if (std::isfinite(acc[i].temp_c)) {
      temp_sum += acc[i].temp_c;
      ++temps;
    }
  }
  const double n = static_cast<double>(last - first + 1);
  const Eigen::Vector3d mean_d = sum / n;
  Segment s;
  s.first_index = first;
  s.count = last - first + 1;
  s.mean = origin + mean_d;
  s.variance = n > 1.0 ? Eigen::Vector3d((sum2 - n * mean_d.cwiseProduct(mean_d)) / (n - 1.0))
                       : Eigen::Vector3d::Zero();
  if (temps > 0)
    s.temp_c = temp_sum / static_cast<double>(temps);
  return make_gyro_hold(s, acc_cal);
}

GyroHold make_gyro_hold(const Segment& segment, const Calibration& acc_cal) {
  if (segment.count == 0)
    throw Error("make_gyro_hold", "a hold of no samples");
  GyroHold h;
  h.first = static_cast<std::size_t>(segment.first_index);
  h.last = h.first + segment.count - 1;
  const Eigen::Vector3d a = acc_cal.apply(segment.mean);
  h.up = a.normalized();
  // Noise of the mean, carried through M, as an angle per tangent axis.
  const Eigen::Matrix3d cov = acc_cal.matrix * segment.variance.asDiagonal() *
                              acc_cal.matrix.transpose() / static_cast<double>(segment.count);
  h.up_std_rad = std::sqrt(cov.trace() / 3.0) / a.norm();
  h.temp_c = segment.temp_c;
  return h;
}

double gyro_pair_residual_deg(std::span<const double> t_s, std::span<const Eigen::Vector3d> rates,
                              const GyroHold& from, const GyroHold& to, const Eigen::Matrix3d& m,
                              const Eigen::Vector3d& bias) {
  const IntegratedRotation r = integrate_rates(t_s, rates, from.last, to.first, m, bias, false);
  return angle_deg(r.rotation.transpose() * from.up, to.up);
}

GyroSolveResult solve_gyro(std::span<const double> t, std::span<const Eigen::Vector3d> rates,
                           std::span<const GyroHold> holds, const GyroSolverOptions& o) {
  validate(t, rates, holds, o);
  GyroSolveResult result;
  GyroCalibration& cal = result.calibration;
  cal.input_units = o.units;
  const bool known_units = o.units != GyroUnits::kRaw;
  const bool priors = o.priors;

  // 1. Bias from stillness: each hold's mean rate is the zero-rate reading at that time;
  //    weighted by its precision (n / variance), with the datasheet prior when units are known.
  // A quiet integer axis still has its quantisation noise (1/12 count^2).
  const double var_floor =
      o.units == GyroUnits::kCounts || o.units == GyroUnits::kRaw ? 1.0 / 12.0 : 1e-30;
  std::vector<HoldRate> hold_rates;
  Eigen::Array3d info = Eigen::Array3d::Zero(), weighted = Eigen::Array3d::Zero();
  for (const GyroHold& h : holds) {
    HoldRate hr = hold_rate(rates, h);
    const Eigen::Array3d var = hr.variance.array().max(var_floor);
    const Eigen::Array3d w = static_cast<double>(hr.count) / var;
    info += w;
    weighted += w * hr.mean.array();
    cal.holds.push_back({t[h.first], t[h.last], hr.count, hr.mean, hr.variance, h.temp_c});
    hold_rates.push_back(hr);
  }
  const double scale0 = nominal_gyro_scale(o.units, o.range_dps);
  Eigen::Array3d bias_info = info;
  if (priors && known_units) {
    const double std_units = o.zero_rate_tolerance_dps * o.sigma_per_tolerance * kDeg / scale0;
    bias_info += 1.0 / (std_units * std_units);  // prior mean 0
  }
  if (holds.empty()) {
    result.reason = "no still holds";
    return result;
  }
  cal.bias = (weighted / bias_info).matrix();
  Eigen::Array3d bias_var = 1.0 / bias_info;
  // Hold means scattered beyond their noise (drift, temperature): the bias is known only as
  // well as that scatter says.
  Eigen::Array3d spread = Eigen::Array3d::Zero();  // std of the hold means, input units
  if (holds.size() > 1) {
    Eigen::Array3d chi2 = Eigen::Array3d::Zero();
    Eigen::Array3d mean_of_means = Eigen::Array3d::Zero();
    for (const HoldRate& hr : hold_rates)
      mean_of_means += hr.mean.array();
    mean_of_means /= static_cast<double>(hold_rates.size());
    for (const HoldRate& hr : hold_rates) {
      const Eigen::Array3d var = hr.variance.array().max(var_floor);
      chi2 += (hr.mean.array() - cal.bias.array()).square() * static_cast<double>(hr.count) / var;
      spread += (hr.mean.array() - mean_of_means).square();
    }
    const double dof = static_cast<double>(holds.size() - 1);
    bias_var *= (chi2 / dof).max(1.0);
    spread = (spread / dof).sqrt();
  }

  // 2. The pairs: consecutive holds, unless the motion between them has a gap.
  std::vector<Pair> pairs;
  const double period = median_dt(t);
  Eigen::Vector3d mean_var = Eigen::Vector3d::Zero();
  for (const HoldRate& hr : hold_rates)
    mean_var += hr.variance;
  mean_var /= static_cast<double>(hold_rates.size());
  for (std::size_t k = 0; k + 1 < holds.size(); ++k) {
    Pair p;
    p.from = k;
    p.to = k + 1;
    const double gap = largest_gap(t, holds[k].last, holds[k + 1].first);
    if (holds[k + 1].lost_before > 0) {
      p.rejected = true;
      p.reason = fmt::format(
          "a gap of {} lost sample(s) in the turn (a FIFO overflow the sensor reported): the "
          "turn cannot be integrated",
          holds[k + 1].lost_before);
    } else if (period > 0.0 && gap > o.max_gap_periods * period) {
      p.rejected = true;
      p.reason = fmt::format(
          "the motion has a gap of {:.3f} s ({:.0f} sample periods): samples "
          "were lost, the turn cannot be integrated",
          gap, gap / period);
    }
    pairs.push_back(p);
  }

  double scale = scale0;
  if (!known_units)
    scale = find_raw_scale(pairs, holds, t, rates, cal.bias);
  result.nominal_scale = scale;
  if (scale <= 0.0) {
    result.reason =
        "the holds do not turn (no pair of holds 10 degrees apart): the gyro's "
        "scale cannot be found";
    return result;
  }
  for (Pair& p : pairs) {
    // Per tangent axis: both gravity directions, plus the random walk of integrated noise.
    const std::size_t steps = holds[p.to].first - holds[p.from].last;
    const double dt = period > 0.0 ? period : 0.01;
    const double walk2 =
        0.5 * mean_var.mean() * scale * scale * dt * dt * static_cast<double>(steps);
    p.sigma = std::sqrt(std::pow(holds[p.from].up_std_rad, 2) +
                        std::pow(holds[p.to].up_std_rad, 2) + walk2);
    p.sigma = std::max(p.sigma, 1e-6);
  }

  // 3. Scale and misalignment: LM on N (M = scale N) from the nominal.
  MatrixPrior prior;
  prior.mean << 1, 0, 0, 0, 1, 0, 0, 0, 1;
  prior.inv_std.setZero();
  if (priors) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const double tol =
            r == c ? (known_units ? o.sensitivity_tolerance : 0.0) : o.cross_axis_tolerance;
        if (tol > 0.0)
          prior.inv_std(3 * r + c) = 1.0 / (tol * o.sigma_per_tolerance);
      }
    }
  }
  auto accepted_pairs = [&] {
    return static_cast<std::size_t>(
        std::count_if(pairs.begin(), pairs.end(), [](const Pair& p) { return !p.rejected; }));
  };
  const std::size_t min_pairs = priors ? o.min_pairs : std::max<std::size_t>(o.min_pairs, 5);
  if (accepted_pairs() < min_pairs) {
    result.reason = fmt::format("{} usable pairs of consecutive holds; at least {} are needed",
                                accepted_pairs(), min_pairs);
  }
  Fit fit{prior.mean, {}};
  int iterations = 0;
  const std::size_t max_rejections = pairs.size() / 4;
  std::size_t rejections = 0;
  while (result.reason.empty()) {
    fit = fit_matrix(fit.n, pairs, holds, t, rates, cal.bias, scale, prior, o);
    iterations += static_cast<int>(fit.summary.iterations.size());
    // Robust scale of the residual angles (MAD of the angles themselves, which are >= 0: use
    // the RMS of the smaller half instead, a consistent and simple estimate).
    std::vector<std::pair<double, std::size_t>> res;
    const Eigen::Matrix3d m = matrix_of(fit.n.data(), scale);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      if (!pairs[i].rejected)
        res.emplace_back(
            gyro_pair_residual_deg(t, rates, holds[pairs[i].from], holds[pairs[i].to], m, cal.bias),
            i);
    }
    if (res.size() <= min_pairs || rejections >= max_rejections)
      break;
    std::sort(res.begin(), res.end());
    double ss = 0.0;
    const std::size_t half = std::max<std::size_t>(1, res.size() / 2);
    for (std::size_t i = 0; i < half; ++i)
      ss += res[i].first * res[i].first;
    // For a 2-D Gaussian error the angle is Rayleigh; the lower half's RMS is ~0.62 sigma_1d *
    // sqrt(2), i.e. sigma_1d ~ rms_low / 0.88.
    const double sigma_deg = std::sqrt(ss / static_cast<double>(half)) / 0.88;
    const auto& [worst, index] = res.back();
    if (worst <= o.reject_floor_deg || worst <= o.reject_sigmas * sigma_deg)
      break;
    pairs[index].rejected = true;
    pairs[index].reason = fmt::format(
        "residual {:.2f} deg is {:.1f} robust sigma of the pairs "
        "(limit {:.1f})",
        worst, worst / sigma_deg, o.reject_sigmas);
    ++rejections;
  }

  // 4. Results: M, the covariance from the information matrix (Gauss-Newton at the solution,
  //    scaled by the excess scatter), residuals per pair, quality.
  cal.matrix = matrix_of(fit.n.data(), scale);
  cal.quality.converged = result.reason.empty() && fit.summary.IsSolutionUsable() &&
                          fit.summary.termination_type == ceres::CONVERGENCE;
  cal.quality.iterations = iterations;
  Eigen::Matrix<double, 9, 9> h = Eigen::Matrix<double, 9, 9>::Zero();
  double rss = 0.0, ss_deg = 0.0, ss_uncal = 0.0, max_deg = 0.0;
  std::size_t used = 0, residual_count = 0;
  const Eigen::Matrix3d nominal = scale * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d nominal_bias = known_units ? Eigen::Vector3d::Zero() : cal.bias;
  for (const Pair& p : pairs) {
    GyroPairRecord rec;
    rec.from_hold = p.from;
    rec.to_hold = p.to;
    rec.rotation_deg = angle_deg(holds[p.from].up, holds[p.to].up);
    rec.rejected = p.rejected;
    rec.reject_reason = p.reason;
    if (!(p.rejected && p.reason.find("gap") != std::string::npos)) {
      rec.residual_deg =
          gyro_pair_residual_deg(t, rates, holds[p.from], holds[p.to], cal.matrix, cal.bias);
      rec.uncalibrated_deg =
          gyro_pair_residual_deg(t, rates, holds[p.from], holds[p.to], nominal, nominal_bias);
    }
    if (!p.rejected) {
      PairCost cost(t, rates, holds[p.from].last, holds[p.to].first, holds[p.from].up,
                    holds[p.to].up, cal.bias, scale, p.sigma);
      Eigen::Vector3d e;
      Eigen::Matrix<double, 3, 9, Eigen::RowMajor> j;
      const double* params[] = {fit.n.data()};
      double* jac[] = {j.data()};
      cost.Evaluate(params, e.data(), jac);
      h += j.transpose() * j;
      rss += e.squaredNorm();
      residual_count += 2;  // the residual is a 3-vector, but only its 2 tangent components move
      ss_deg += rec.residual_deg * rec.residual_deg;
      ss_uncal += rec.uncalibrated_deg * rec.uncalibrated_deg;
      max_deg = std::max(max_deg, rec.residual_deg);
      ++used;
    }
    cal.pairs.push_back(rec);
  }
  Eigen::Matrix<double, 9, 9> h_prior = Eigen::Matrix<double, 9, 9>::Zero();
  h_prior.diagonal() = prior.inv_std.cwiseProduct(prior.inv_std);
  const Eigen::Matrix<double, 9, 9> info_n = h + h_prior;
  const double dof = static_cast<double>(residual_count) - kMatrixParams;
  const double excess = dof > 0.0 ? std::max(1.0, rss / dof) : 1.0;
  cal.quality.pairs = used;
  if (used > 0) {
    cal.quality.residual_rms_deg = std::sqrt(ss_deg / static_cast<double>(used));
    cal.quality.uncalibrated_rms_deg = std::sqrt(ss_uncal / static_cast<double>(used));
  }
  cal.quality.residual_max_deg = max_deg;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(info_n);
  const double lmin = eig.eigenvalues().minCoeff(), lmax = eig.eigenvalues().maxCoeff();
  cal.quality.condition_number =
      lmin > 0.0 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();

  cal.parameter_names = {"m00", "m01", "m02", "m10", "m11", "m12",
                         "m20", "m21", "m22", "b0",  "b1",  "b2"};
  cal.covariance = Eigen::MatrixXd::Zero(12, 12);
  if (lmin > 0.0) {
    // The bias comes from the holds alone and M from the turns given that bias: the two blocks
    // are estimated separately, so their cross-covariance is left at zero.
    cal.covariance.topLeftCorner(9, 9) = info_n.inverse() * (excess * scale * scale);
    for (int j = 0; j < kMatrixParams; ++j) {
      if (prior.inv_std(j) > 0.0 &&
          std::sqrt(cal.covariance(j, j)) > 0.5 * scale / prior.inv_std(j))
        cal.prior_dominated.push_back(cal.parameter_names[static_cast<std::size_t>(j)]);
    }
  } else {
    cal.covariance.topLeftCorner(9, 9).setConstant(std::numeric_limits<double>::infinity());
  }
  cal.covariance.bottomRightCorner(3, 3) = bias_var.matrix().asDiagonal();
  cal.parameter_std = cal.covariance.diagonal().cwiseSqrt();
  cal.quality.bias_std_dps = bias_var.sqrt().maxCoeff() * scale / kDeg;
  cal.quality.bias_spread_dps = spread.maxCoeff() * scale / kDeg;

  // 5. Quality gate.
  if (!result.reason.empty())
    return result;
  if (!cal.quality.converged) {
    result.reason = "the gyro solver did not converge: " + fit.summary.message;
    return result;
  }
  if (!(lmin > 0.0) || cal.quality.condition_number > 1e8) {
    result.reason =
        "the turns do not determine every term of the gyro matrix: turn about "
        "each axis between holds";
    return result;
  }
  if (cal.quality.residual_rms_deg > o.max_residual_rms_deg) {
    result.reason = fmt::format("gyro residual {:.2f} deg RMS over the turns exceeds {:.2f} deg",
                                cal.quality.residual_rms_deg, o.max_residual_rms_deg);
    return result;
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double k = cal.matrix(axis, axis) / scale;
    if (k < o.min_scale || k > o.max_scale) {
      result.reason = fmt::format(
          "gyro scale of axis {} is {:.3f} of the nominal (limits {} to "
          "{})",
          "xyz"[axis], k, o.min_scale, o.max_scale);
      return result;
    }
  }
  result.accepted = true;
  return result;
}

}  // namespace accelcal::calib
