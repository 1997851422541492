// The static-segment detector: finds the stretches of a sample stream where the sensor was held
// still, streaming (O(1) per sample, no allocation), the same code live in the daemon and offline
// in `accelcal segments` / `solve`. Design and reasons: docs/detector.md.
//
// Samples are grouped into short time windows ("blocks", window_s). A block is still when
//  - its variance (summed over the axes) is at most threshold_factor x the noise floor,
//  - its mean has not stepped from the previous block's by more than noise explains, and
//  - its mean has not drifted from the current hold's mean by more than drift_factor x floor.
// The noise floor is estimated from the stream itself: the lowest mean block variance over any
// floor_window_s seen so far (noise is always present and motion only adds variance, so the
// quietest second of the stream is the noise), slowly relaxed upward so it can follow a change.
// No initial still period is needed, and every test is a ratio of variances, so the detector
// gives the same segments in g, m/s^2 or raw counts with any offset.
// A run of still blocks is a hold; its first and last edge_trim_s are dropped (the hand settling
// and starting to move), and what remains is emitted as a Segment if it lasts min_hold_s and its
// variance still passes against the (by then better known) floor. A jolt inside a hold breaks
// the run: the parts before and after become separate segments, or are dropped if too short.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "accelcal/sample.hpp"
#include "accelcal/segment.hpp"

namespace accelcal::calib {

struct DetectorOptions {
  double min_hold_s = 1.0;  // shortest segment emitted (after trimming)
  double window_s = 0.2;    // block length; a block also has at least min_block_samples
  std::size_t min_block_samples = 8;
  double edge_trim_s = 0.2;       // dropped at each end of a hold (rounded up to whole blocks)
  double threshold_factor = 6.0;  // block variance / noise floor above which the block moves
  double step_factor = 8.0;       // mean step between blocks / its noise-predicted size (chi2(3)/3)
  // The step test counts a block as at most this many samples. At high rates block means are so
  // precise that a hand's slow wobble (~1 deg/s) would look like motion; the cap keeps the test
  // as sensitive at 1 kHz as at ~100 Hz.
  std::size_t step_max_samples = 25;
  double drift_factor = 4.0;        // |block mean - hold mean|^2 / noise floor
  double floor_window_s = 1.0;      // length over which block variances are averaged for the floor
  double floor_recovery_s = 120.0;  // time for the floor to double when nothing quieter comes
  double max_gap_s = 0.5;           // a larger gap between time stamps ends the hold
  // A configured threshold instead of the estimate: block variance (sum of the three axes,
  // input units^2) above which a block moves. The noise floor is then threshold/threshold_factor.
  std::optional<double> variance_threshold;
};

// Where the current hold stands, for the daemon's progress bar.
struct HoldProgress {
  bool still = false;     // the latest block was still
  double still_s = 0.0;   // duration of the current hold so far (untrimmed)
  double kept_s = 0.0;    // what would be kept of it after trimming both edges
  double fraction = 0.0;  // kept_s / min_hold_s, at most 1
};

// Counters of what the detector met (no throwing or logging on the sample path).
struct DetectorCounters {
  std::uint64_t samples = 0;         // accepted samples
  std::uint64_t nonfinite = 0;       // samples skipped: NaN or infinite value or time
  std::uint64_t time_backwards = 0;  // samples skipped: time stamp not after the previous one
  std::uint64_t gaps = 0;            // gaps longer than max_gap_s
  std::uint64_t blocks = 0;
  std::uint64_t segments = 0;       // emitted
  std::uint64_t dropped_short = 0;  // holds shorter than min_hold_s after trimming
  std::uint64_t dropped_noisy = 0;  // holds whose variance failed against the final floor
};

class StaticDetector {
 public:
  // Throws accelcal::Error naming the bad option (non-positive durations or factors).
  explicit StaticDetector(DetectorOptions options = {});

  // Feeds one sample; returns a segment when this sample ended a hold.
  std::optional<Segment> push(const Sample& sample);
  // Ends the stream: closes the open block and returns the last hold if it qualifies.
  std::optional<Segment> flush();
  // Forgets everything but the options (and, if keep_floor, the noise floor).
  void reset(bool keep_floor = false);

  HoldProgress progress() const;
  // Per-sample noise variance summed over the three axes (input units^2); 0 before the first
  // block. noise_rms() is the per-axis RMS noise: sqrt(noise_variance() / 3).
  double noise_variance() const;
  double noise_rms() const;
  const DetectorCounters& counters() const { return counters_; }
  const DetectorOptions& options() const { return options_; }

 private:
  // Count, mean and sum of squared deviations per axis (combined with Chan's formula).
  struct Moments {
    std::size_t n = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Vector3d m2 = Eigen::Vector3d::Zero();
    void add(const Moments& other);
    Eigen::Vector3d variance() const;
  };
  // One closed block.
  struct Block {
    Moments moments;
    std::uint64_t first_index = 0;
    double start_t_s = 0.0;
    double end_t_s = 0.0;
    double temp_sum = 0.0;
    std::size_t temp_count = 0;
    double variance_sum() const;
  };
  // A hold in progress: the blocks kept so far, and the last `trim` blocks not yet kept.
  struct Run {
    std::size_t blocks = 0;
    double start_t_s = 0.0;
    double end_t_s = 0.0;
    Moments kept;
    std::uint64_t kept_first_index = 0;
    double kept_start_t_s = 0.0;
    double kept_end_t_s = 0.0;
    double temp_sum = 0.0;
    std::size_t temp_count = 0;
    Moments all;  // every block of the run: the reference for the drift test
  };
  static constexpr std::size_t kMaxTrimBlocks = 16;
  static constexpr std::size_t kMaxFloorBlocks = 64;

  void start_block(const Sample& sample);
  std::optional<Segment> close_block();
  std::optional<Segment> end_run();
  bool block_is_still(const Block& b) const;
  void update_floor(const Block& b);
  void keep(const Block& b);
  double floor() const;

  DetectorOptions options_;
  std::size_t trim_blocks_ = 0;
  std::size_t floor_blocks_ = 0;
  double floor_growth_ = 1.0;  // per block

  // The open block, accumulated relative to its first sample so large offsets lose no digits.
  bool block_open_ = false;
  Eigen::Vector3d ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq_ = Eigen::Vector3d::Zero();
  std::size_t block_n_ = 0;
  std::uint64_t block_first_index_ = 0;
  double block_start_t_s_ = 0.0;
  double block_temp_sum_ = 0.0;
  std::size_t block_temp_count_ = 0;

  std::uint64_t next_index_ = 0;  // index of the next sample in the stream
  double last_t_s_ = 0.0;
  bool have_last_t_ = false;

  std::optional<Block> previous_block_;  // for the step test
  bool previous_still_ = false;
  Run run_;
  std::array<Block, kMaxTrimBlocks> pending_{};  // ring: the run's latest blocks, not yet kept
  std::size_t pending_head_ = 0, pending_size_ = 0;

  // Noise floor: ring of recent block variances and the running minimum of their mean.
  std::array<double, kMaxFloorBlocks> floor_ring_{};
  std::size_t floor_head_ = 0, floor_size_ = 0;
  double floor_ring_sum_ = 0.0;
  double floor_estimate_ = 0.0;  // 0 = none yet
  DetectorCounters counters_;
};

}  // namespace accelcal::calib
