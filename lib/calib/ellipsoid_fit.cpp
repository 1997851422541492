#include "calib/ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>

namespace accelcal::calib {

namespace {

// Points are centred on their mean and scaled to unit RMS radius before the least squares, so
// raw counts (~32768 +- 4000) and readings in g condition the design matrix alike.
struct Normalised {
  std::vector<Eigen::Vector3d> z;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double scale = 1.0;
};

Normalised normalise(const std::vector<Eigen::Vector3d>& points) {
  Normalised n;
  for (const auto& p : points)
    n.mean += p;
  n.mean /= static_cast<double>(points.size());
  double ss = 0.0;
  for (const auto& p : points)
    ss += (p - n.mean).squaredNorm();
  n.scale = std::sqrt(ss / static_cast<double>(points.size()));
  n.z.reserve(points.size());
  for (const auto& p : points)
    n.z.push_back((p - n.mean) / n.scale);
  return n;
}

// Least squares with a rank check: nullopt when the geometry cannot determine the unknowns.
std::optional<Eigen::VectorXd> least_squares(const Eigen::MatrixXd& a, const Eigen::VectorXd& y) {
  if (a.rows() < a.cols())
    return std::nullopt;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-9);
  if (qr.rank() < a.cols())
    return std::nullopt;
  return Eigen::VectorXd(qr.solve(y));
}

// From the quadric (z - c)^T Q (z - c) = 1 in normalised coordinates to |M (p - b)| = 1.
std::optional<EllipsoidFit> from_quadric(const Eigen::Matrix3d& q, const Eigen::Vector3d& v,
                                         const Normalised& n, EllipsoidKind kind) {
  // Quadric: z^T Q z + 2 v^T z = 1  ->  centre c = -Q^-1 v, (z-c)^T Q (z-c) = 1 + c^T Q c.
  Eigen::LDLT<Eigen::Matrix3d> ldlt(q);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
    return std::nullopt;
  const Eigen::Vector3d c = -ldlt.solve(v);
  const double k = 1.0 + c.dot(q * c);
  if (!(k > 0.0) || !std::isfinite(k))
    return std::nullopt;
  const Eigen::Matrix3d shape = q / k;
  Eigen::LLT<Eigen::Matrix3d> llt(shape);
  if (llt.info() != Eigen::Success)
    return std::nullopt;
  EllipsoidFit fit;
  fit.matrix = Eigen::Matrix3d(llt.matrixU()) / n.scale;  // shape = U^T U, U upper, diag > 0
  fit.center = n.mean + n.scale * c;
  fit.kind = kind;
  if (!fit.matrix.allFinite() || !fit.center.allFinite())
    return std::nullopt;
  return fit;
}

std::optional<EllipsoidFit> fit_general(const Normalised& n) {
  const auto rows = static_cast<Eigen::Index>(n.z.size());
  Eigen::MatrixXd a(rows, 9);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto& z = n.z[static_cast<std::size_t>(i)];
    a.row(i) << z.x() * z.x(), z.y() * z.y(), z.z() * z.z(), 2 * z.x() * z.y(), 2 * z.x() * z.z(),
        2 * z.y() * z.z(), 2 * z.x(), 2 * z.y(), 2 * z.z();
  }
  const auto x = least_squares(a, Eigen::VectorXd::Ones(rows));
  if (!x)
    return std::nullopt;
  const Eigen::VectorXd& s = *x;
  Eigen::Matrix3d q;
  q << s(0), s(3), s(4), s(3), s(1), s(5), s(4), s(5), s(2);
  return from_quadric(q, s.tail<3>(), n, EllipsoidKind::kGeneral);
}

std::optional<EllipsoidFit> fit_axis_aligned(const Normalised& n) {
  const auto rows = static_cast<Eigen::Index>(n.z.size());
  Eigen::MatrixXd a(rows, 6);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto& z = n.z[static_cast<std::size_t>(i)];
    a.row(i) << z.x() * z.x(), z.y() * z.y(), z.z() * z.z(), 2 * z.x(), 2 * z.y(), 2 * z.z();
  }
  const auto x = least_squares(a, Eigen::VectorXd::Ones(rows));
  if (!x)
    return std::nullopt;
  const Eigen::Matrix3d q = x->head<3>().asDiagonal();
  return from_quadric(q, x->tail<3>(), n, EllipsoidKind::kAxisAligned);
}

std::optional<EllipsoidFit> fit_sphere(const Normalised& n) {
  // |z|^2 + 2 v^T z + d = 0: linear in (v, d).
  const auto rows = static_cast<Eigen::Index>(n.z.size());
  Eigen::MatrixXd a(rows, 4);
  Eigen::VectorXd y(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto& z = n.z[static_cast<std::size_t>(i)];
    a.row(i) << 2 * z.x(), 2 * z.y(), 2 * z.z(), 1.0;
    y(i) = -z.squaredNorm();
  }
  const auto x = least_squares(a, y);
  if (!x)
    return std::nullopt;
  const Eigen::Vector3d c = -x->head<3>();
  const double r2 = c.squaredNorm() - (*x)(3);
  if (!(r2 > 0.0))
    return std::nullopt;
  EllipsoidFit fit;
  fit.matrix = Eigen::Matrix3d::Identity() / (std::sqrt(r2) * n.scale);
  fit.center = n.mean + n.scale * c;
  fit.kind = EllipsoidKind::kSphere;
  return fit;
}

}  // namespace

std::optional<EllipsoidFit> fit_ellipsoid(const std::vector<Eigen::Vector3d>& points,
                                          EllipsoidKind richest) {
  if (points.size() < 4)
    return std::nullopt;
  const Normalised n = normalise(points);
  if (!(n.scale > 0.0) || !std::isfinite(n.scale))
    return std::nullopt;
  if (richest == EllipsoidKind::kGeneral && points.size() >= 9) {
    if (auto fit = fit_general(n))
      return fit;
  }
  if (richest != EllipsoidKind::kSphere && points.size() >= 6) {
    if (auto fit = fit_axis_aligned(n))
      return fit;
  }
  return fit_sphere(n);
}

}  // namespace accelcal::calib
