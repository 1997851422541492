#include "calib/static_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::calib {

namespace {
void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw Error(std::string("detector option ") + name, "must be finite and positive");
}
void require_non_negative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw Error(std::string("detector option ") + name, "must be finite and non-negative");
}
}  // namespace

void StaticDetector::Moments::add(const Moments& other) {
  if (other.n == 0)
    return;
  if (n == 0) {
    *this = other;
    return;
  }
  const double na = static_cast<double>(n), nb = static_cast<double>(other.n);
  const double total = na + nb;
  const Eigen::Vector3d delta = other.mean - mean;
  mean += delta * (nb / total);
  m2 += other.m2 + delta.cwiseProduct(delta) * (na * nb / total);
  n += other.n;
}

Eigen::Vector3d StaticDetector::Moments::variance() const {
  return n > 1 ? Eigen::Vector3d(m2 / static_cast<double>(n - 1)) : Eigen::Vector3d::Zero();
}

double StaticDetector::Block::variance_sum() const {
  return moments.variance().sum();
}

StaticDetector::StaticDetector(DetectorOptions options) : options_(options) {
  require_positive(options_.min_hold_s, "min_hold_s");
  require_positive(options_.window_s, "window_s");
  require_non_negative(options_.edge_trim_s, "edge_trim_s");
  require_positive(options_.threshold_factor, "threshold_factor");
  require_positive(options_.step_factor, "step_factor");
  require_positive(options_.drift_factor, "drift_factor");
  require_positive(options_.floor_window_s, "floor_window_s");
  require_positive(options_.floor_recovery_s, "floor_recovery_s");
  require_positive(options_.max_gap_s, "max_gap_s");
  if (options_.step_max_samples < 1)
    throw Error("detector option step_max_samples", "must be at least 1");
  if (options_.min_block_samples < 2)
    throw Error("detector option min_block_samples", "must be at least 2 (a variance needs two)");
  if (options_.variance_threshold)
    require_positive(*options_.variance_threshold, "variance_threshold");

  // Small epsilon: 0.2 / 0.2 must give one block, not two.
  const double eps = 1e-9;
  trim_blocks_ =
      static_cast<std::size_t>(std::ceil(options_.edge_trim_s / options_.window_s - eps));
  if (trim_blocks_ > kMaxTrimBlocks)
    throw Error("detector option edge_trim_s",
                "at most " + std::to_string(kMaxTrimBlocks) + " windows (window_s) long");
  floor_blocks_ =
      static_cast<std::size_t>(std::ceil(options_.floor_window_s / options_.window_s - eps));
  floor_blocks_ = std::clamp<std::size_t>(floor_blocks_, 1, kMaxFloorBlocks);
  floor_growth_ = std::exp2(options_.window_s / options_.floor_recovery_s);
}

void StaticDetector::reset(bool keep_floor) {
  const double floor_estimate = floor_estimate_;
  *this = StaticDetector(options_);
  if (keep_floor)
    floor_estimate_ = floor_estimate;
}

double StaticDetector::floor() const {
  if (options_.variance_threshold)
    return *options_.variance_threshold / options_.threshold_factor;
  return floor_estimate_;
}

double StaticDetector::noise_variance() const {
  return floor();
}

double StaticDetector::noise_rms() const {
  return std::sqrt(floor() / 3.0);
}

std::optional<Segment> StaticDetector::push(const Sample& sample) {
  if (!std::isfinite(sample.t_s) || !sample.v.allFinite()) {
    ++counters_.nonfinite;
    return std::nullopt;
  }
  if (have_last_t_ && !(sample.t_s > last_t_s_)) {
    ++counters_.time_backwards;
    return std::nullopt;
  }

  std::optional<Segment> out;
  if (have_last_t_ && sample.t_s - last_t_s_ > options_.max_gap_s) {
    // A dropout: nobody knows what happened in between, so the hold ends here.
    ++counters_.gaps;
    if (block_open_)
      out = close_block();
    if (auto ended = end_run())
      out = ended;
    previous_block_.reset();
    previous_still_ = false;
  } else if (block_open_ && block_n_ >= options_.min_block_samples &&
             sample.t_s >= block_start_t_s_ + options_.window_s) {
    out = close_block();
  }

  if (!block_open_)
    start_block(sample);
  const Eigen::Vector3d d = sample.v - ref_;
  sum_ += d;
  sum_sq_ += d.cwiseProduct(d);
  ++block_n_;
  if (std::isfinite(sample.temp_c)) {
    block_temp_sum_ += sample.temp_c;
    ++block_temp_count_;
  }
  ++next_index_;
  last_t_s_ = sample.t_s;
  have_last_t_ = true;
  ++counters_.samples;
  return out;
}

std::optional<Segment> StaticDetector::flush() {
  std::optional<Segment> out;
  if (block_open_)
    out = close_block();
  if (auto ended = end_run())
    out = ended;
  previous_block_.reset();
  previous_still_ = false;
  have_last_t_ = false;
  return out;
}

void StaticDetector::start_block(const Sample& sample) {
  block_open_ = true;
  ref_ = sample.v;
  sum_.setZero();
  sum_sq_.setZero();
  block_n_ = 0;
  block_first_index_ = next_index_;
  block_start_t_s_ = sample.t_s;
  block_temp_sum_ = 0.0;
  block_temp_count_ = 0;
}

std::optional<Segment> StaticDetector::close_block() {
  Block b;
  const double n = static_cast<double>(block_n_);
  b.moments.n = block_n_;
  b.moments.mean = ref_ + sum_ / n;
  b.moments.m2 = (sum_sq_ - sum_.cwiseProduct(sum_) / n).cwiseMax(0.0);
  b.first_index = block_first_index_;
  b.start_t_s = block_start_t_s_;
  b.end_t_s = last_t_s_;
  b.temp_sum = block_temp_sum_;
  b.temp_count = block_temp_count_;
  block_open_ = false;
  ++counters_.blocks;

  update_floor(b);
  const bool still = block_is_still(b);
  std::optional<Segment> out;
  if (!still) {
    out = end_run();
  } else {
    if (run_.blocks > 0) {
      // Slow creep that no single step shows: the block wandered off the hold's mean.
      const Eigen::Vector3d dev = b.moments.mean - run_.all.mean;
      if (dev.squaredNorm() > options_.drift_factor * floor())
        out = end_run();
    }
    keep(b);
  }
  previous_block_ = b;
  previous_still_ = still;
  return out;
}

bool StaticDetector::block_is_still(const Block& b) const {
  const double fl = floor();
  const double var = b.variance_sum();
  if (var > options_.threshold_factor * fl)
    return false;
  if (previous_block_ && previous_still_) {
    // Two still blocks' means differ by noise only: E|d|^2 = tr(var_a)/n_a + tr(var_b)/n_b.
    // The floor bounds each variance from below so a quantised, constant block cannot make any
    // step look significant.
    const Block& p = *previous_block_;
    const auto capped = [this](std::size_t n) {
      return static_cast<double>(std::min(n, options_.step_max_samples));
    };
    const double expected = std::max(var, fl) / capped(b.moments.n) +
                            std::max(p.variance_sum(), fl) / capped(p.moments.n);
    const double step = (b.moments.mean - p.moments.mean).squaredNorm();
    if (step > options_.step_factor * expected)
      return false;
  }
  return true;
}

void StaticDetector::update_floor(const Block& b) {
  if (options_.variance_threshold)
    return;
  const double var = b.variance_sum();
  floor_ring_[floor_head_] = var;
  floor_head_ = (floor_head_ + 1) % floor_blocks_;
  floor_size_ = std::min(floor_size_ + 1, floor_blocks_);
  // Until a full window has been seen, the partial mean bootstraps the estimate.
  if (floor_size_ < floor_blocks_ && floor_estimate_ > 0.0)
    return;
  double sum = 0.0;
  for (std::size_t i = 0; i < floor_size_; ++i)
    sum += floor_ring_[i];
  const double candidate = sum / static_cast<double>(floor_size_);
  if (floor_estimate_ > 0.0)
    floor_estimate_ *= floor_growth_;
  // A window of exactly zero variance (stuck or coarsely quantised data) says nothing about
  // the noise; it must not drive the floor to zero and make every other block "moving".
  if (candidate > 0.0 && (floor_estimate_ == 0.0 || candidate < floor_estimate_))
    floor_estimate_ = candidate;
}

void StaticDetector::keep(const Block& b) {
  if (run_.blocks == 0) {
    run_.start_t_s = b.start_t_s;
    run_.all = Moments{};
  }
  ++run_.blocks;
  run_.end_t_s = b.end_t_s;
  run_.all.add(b.moments);

  // The newest `trim` blocks wait in a ring; a block leaving it is kept unless it was one of
  // the first `trim` blocks of the run. Whatever is left in the ring at the end is dropped.
  const Block* leaving = &b;
  Block oldest;
  if (trim_blocks_ > 0) {
    if (pending_size_ < trim_blocks_) {
      pending_[(pending_head_ + pending_size_) % trim_blocks_] = b;
      ++pending_size_;
      return;
    }
    oldest = pending_[pending_head_];
    pending_[pending_head_] = b;
    pending_head_ = (pending_head_ + 1) % trim_blocks_;
    leaving = &oldest;
  }
  const std::size_t leaving_position = run_.blocks - trim_blocks_;  // 1-based in the run
  if (leaving_position <= trim_blocks_)
    return;
  if (run_.kept.n == 0) {
    run_.kept_first_index = leaving->first_index;
    run_.kept_start_t_s = leaving->start_t_s;
  }
  run_.kept.add(leaving->moments);
  run_.kept_end_t_s = leaving->end_t_s;
  run_.temp_sum += leaving->temp_sum;
  run_.temp_count += leaving->temp_count;
}

std::optional<Segment> StaticDetector::end_run() {
  if (run_.blocks == 0)
    return std::nullopt;
  const Run run = run_;
  run_ = Run{};
  pending_head_ = pending_size_ = 0;

  const double duration = run.kept.n > 0 ? run.kept_end_t_s - run.kept_start_t_s : 0.0;
  if (run.kept.n < 2 || duration < options_.min_hold_s) {
    ++counters_.dropped_short;
    return std::nullopt;
  }
  // Blocks were judged against the floor known at the time; at the very start of a stream that
  // may have been the quietest part of a movement. Re-judge the whole hold now.
  const Eigen::Vector3d variance = run.kept.variance();
  if (variance.sum() > options_.threshold_factor * floor()) {
    ++counters_.dropped_noisy;
    return std::nullopt;
  }
  Segment s;
  s.first_index = run.kept_first_index;
  s.count = run.kept.n;
  s.start_t_s = run.kept_start_t_s;
  s.end_t_s = run.kept_end_t_s;
  s.mean = run.kept.mean;
  s.variance = variance;
  s.temp_c = run.temp_count > 0 ? run.temp_sum / static_cast<double>(run.temp_count)
                                : std::numeric_limits<double>::quiet_NaN();
  ++counters_.segments;
  return s;
}

HoldProgress StaticDetector::progress() const {
  HoldProgress p;
  p.still = previous_still_ && run_.blocks > 0;
  if (!p.still)
    return p;
  p.still_s = run_.end_t_s - run_.start_t_s;
  p.kept_s = std::max(0.0, p.still_s - 2.0 * static_cast<double>(trim_blocks_) * options_.window_s);
  p.fraction = std::min(1.0, p.kept_s / options_.min_hold_s);
  return p;
}

}  // namespace accelcal::calib
