#include "calib/orientation_set.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "accelcal/error.hpp"

namespace accelcal::calib {

namespace {
constexpr double kRecentreFraction = 0.01;  // re-cluster when the centre moves by 1 % of |g|

Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}
}  // namespace

OrientationSet::OrientationSet(OrientationSetOptions options) : options_(options) {
  if (!(options_.max_angle_deg > 0.0 && options_.max_angle_deg <= 90.0))
    throw Error("orientation set max_angle_deg", "must be in (0, 90] degrees");
  if (!options_.centre.allFinite())
    throw Error("orientation set centre", "must be finite");
  cos_max_angle_ = std::cos(options_.max_angle_deg * std::numbers::pi / 180.0);
  if (options_.centre_mode == CentreMode::kZero)
    centre_ = Eigen::Vector3d::Zero();
  else if (options_.centre_mode == CentreMode::kGiven)
    centre_ = options_.centre;
}

void OrientationSet::clear() {
  segments_.clear();
  marks_.clear();
  orientations_.clear();
  last_index_ = 0;
  if (options_.centre_mode == CentreMode::kAuto)
    centre_.reset();
}

bool OrientationSet::add(const Segment& segment) {
  if (segment.count == 0 || !segment.mean.allFinite())
    return false;
  const std::size_t before = orientations_.size();
  segments_.push_back(segment);
  marks_.push_back({});
  // In kAuto mode a moved centre re-clusters everything, this segment included.
  const bool reclustered = options_.centre_mode == CentreMode::kAuto && update_auto_centre();
  if (!reclustered)
    assign(segments_.size() - 1);
  last_index_ = marks_.back().orientation;
  return orientations_.size() > before;
}

bool OrientationSet::update_auto_centre() {
  const std::optional<Eigen::Vector3d> estimate = estimate_centre();
  if (!estimate)
    return false;
  const bool moved =
      !centre_ || (*estimate - *centre_).norm() > kRecentreFraction * std::max(radius_, 0.0);
  if (!moved)
    return false;
  centre_ = estimate;
  double r = 0.0;
  for (const Segment& s : segments_)
    r += (s.mean - *centre_).norm();
  radius_ = r / static_cast<double>(segments_.size());
  recluster();
  return true;
}

std::optional<Eigen::Vector3d> OrientationSet::estimate_centre() const {
  if (segments_.empty())
    return std::nullopt;
  Eigen::Vector3d lo = segments_.front().mean, hi = lo;
  for (const Segment& s : segments_) {
    lo = lo.cwiseMin(s.mean);
    hi = hi.cwiseMax(s.mean);
  }
  const Eigen::Vector3d midrange = 0.5 * (lo + hi);
  if (segments_.size() < 4)
    return midrange;

  // Algebraic sphere fit |p|^2 = 2 c.p + k, in coordinates shifted to the midrange and scaled
  // by the spread so that large raw offsets do not ruin the conditioning.
  const double scale = std::max((hi - lo).maxCoeff() * 0.5, std::numeric_limits<double>::min());
  const auto n = static_cast<Eigen::Index>(segments_.size());
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = (segments_[static_cast<std::size_t>(i)].mean - midrange) / scale;
    a.row(i) << 2.0 * p.transpose(), 1.0;
    rhs[i] = p.squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv[3] > 1e-6 * sv[0]))
    return midrange;  // the poses do not yet span a sphere
  const Eigen::VectorXd x = svd.solve(rhs);
  const Eigen::Vector3d c = x.head<3>();
  const double r2 = x[3] + c.squaredNorm();
  if (!(r2 > 0.0))
    return midrange;
  const double r = std::sqrt(r2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ri =
        (((segments_[static_cast<std::size_t>(i)].mean - midrange) / scale) - c).norm();
    if (ri < 0.5 * r || ri > 1.5 * r)
      return midrange;  // not a sphere yet (e.g. a bad segment); keep the rough centre
  }
  return Eigen::Vector3d(midrange + scale * c);
}

void OrientationSet::recluster() {
  orientations_.clear();
  for (std::size_t i = 0; i < segments_.size(); ++i)
    assign(i);
}

void OrientationSet::assign(std::size_t segment_index) {
  const Segment& s = segments_[segment_index];
  const Eigen::Vector3d c = centre_.value_or(Eigen::Vector3d::Zero());
  const Eigen::Vector3d u = unit_or_zero(s.mean - c);

  // Nearest existing orientation by angle between directions.
  std::size_t best = orientations_.size();
  double best_cos = -2.0;
  for (std::size_t j = 0; j < orientations_.size(); ++j) {
    const double cj = u.dot(unit_or_zero(orientations_[j].mean - c));
    if (cj > best_cos) {
      best_cos = cj;
      best = j;
    }
  }
  if (best == orientations_.size() || best_cos < cos_max_angle_) {
    Orientation o;
    o.first_t_s = s.start_t_s;
    o.last_t_s = s.end_t_s;
    orientations_.push_back(o);
    best = orientations_.size() - 1;
  }
  marks_[segment_index].orientation = best;

  // Merge: sample-weighted mean; pooled within-segment variance (the noise, not the small
  // differences between revisits); sample-weighted temperature over segments that have one.
  Orientation& o = orientations_[best];
  const double n_old = static_cast<double>(o.samples);
  const double n_new = static_cast<double>(s.count);
  const double dof_old = static_cast<double>(o.samples - o.segments);
  const double dof_new = s.count > 0 ? static_cast<double>(s.count - 1) : 0.0;
  o.mean = (o.mean * n_old + s.mean * n_new) / (n_old + n_new);
  if (dof_old + dof_new > 0.0)
    o.variance = (o.variance * dof_old + s.variance * dof_new) / (dof_old + dof_new);
  if (std::isfinite(s.temp_c)) {
    // Weight of the temperatures merged so far: samples of segments with a temperature.
    double w_old = 0.0;
    for (std::size_t k = 0; k < segment_index; ++k)
      if (marks_[k].orientation == best && std::isfinite(segments_[k].temp_c))
        w_old += static_cast<double>(segments_[k].count);
    o.temp_c = std::isfinite(o.temp_c) ? (o.temp_c * w_old + s.temp_c * n_new) / (w_old + n_new)
                                       : s.temp_c;
  }
  o.samples += s.count;
  o.segments += 1;
  o.first_t_s = std::min(o.first_t_s, s.start_t_s);
  o.last_t_s = std::max(o.last_t_s, s.end_t_s);
}

std::vector<Orientation> OrientationSet::accepted() const {
  std::vector<Orientation> out;
  for (std::size_t j = 0; j < orientations_.size(); ++j)
    if (!rejected(j))
      out.push_back(orientations_[j]);
  return out;
}

std::vector<std::size_t> OrientationSet::accepted_indices() const {
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < orientations_.size(); ++j)
    if (!rejected(j))
      out.push_back(j);
  return out;
}

std::size_t OrientationSet::accepted_count() const {
  std::size_t n = 0;
  for (std::size_t j = 0; j < orientations_.size(); ++j)
    n += rejected(j) ? 0 : 1;
  return n;
}

void OrientationSet::reject(std::size_t index, const std::string& reason) {
  if (index >= orientations_.size())
    throw Error("orientation set reject", "no orientation " + std::to_string(index) + " (have " +
                                              std::to_string(orientations_.size()) + ")");
  for (Mark& m : marks_)
    if (m.orientation == index) {
      m.rejected = true;
      m.reason = reason;
    }
}

void OrientationSet::clear_rejections() {
  for (Mark& m : marks_) {
    m.rejected = false;
    m.reason.clear();
  }
}

bool OrientationSet::rejected(std::size_t index) const {
  bool any = false;
  for (const Mark& m : marks_) {
    if (m.orientation != index)
      continue;
    if (!m.rejected)
      return false;
    any = true;
  }
  return any;
}

std::string OrientationSet::reject_reason(std::size_t index) const {
  if (!rejected(index))
    return {};
  for (const Mark& m : marks_)
    if (m.orientation == index)
      return m.reason;
  return {};
}

void OrientationSet::set_centre(const Eigen::Vector3d& centre) {
  if (!centre.allFinite())
    throw Error("orientation set centre", "must be finite");
  options_.centre_mode = CentreMode::kGiven;
  options_.centre = centre;
  centre_ = centre;
  recluster();
}

std::optional<Eigen::Vector3d> OrientationSet::centre() const {
  return centre_;
}

Eigen::Vector3d OrientationSet::direction(std::size_t index) const {
  return unit_or_zero(orientations_.at(index).mean - centre_.value_or(Eigen::Vector3d::Zero()));
}

}  // namespace accelcal::calib
