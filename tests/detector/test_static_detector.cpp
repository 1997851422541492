// The static detector against simulated sessions with a known truth (lib/sim) and against the
// xsens recording that IMU-TK ships as its test data.
#include "calib/static_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "accelcal/error.hpp"
#include "sim/simulated_accelerometer.hpp"
#include "xsens/xsens_recording.hpp"

namespace accelcal::calib {
namespace {

struct Session {
  std::vector<Sample> samples;
  std::vector<sim::StillInterval> truth;
};

Session simulate(const sim::OperatorScript& script, const sim::SensorModelOptions& sensor = {},
                 InputUnits units = InputUnits::kG) {
  sim::SimulatedAccelerometer acc(
      sim::Operator(script),
      sim::SensorModel(sim::random_mpu6050_error(script.seed, units), sensor));
  Session s;
  s.samples = acc.generate_all();
  s.truth = acc.op().still_intervals();
  return s;
}

std::vector<Segment> detect(const std::vector<Sample>& samples, const DetectorOptions& o = {}) {
  StaticDetector d(o);
  std::vector<Segment> out;
  for (const Sample& s : samples)
    if (auto seg = d.push(s))
      out.push_back(*seg);
  if (auto seg = d.flush())
    out.push_back(*seg);
  return out;
}

// How far inside a true still interval a segment may start or end: the trim, plus up to one
// window for the block in which the motion began or ended (blocks are not aligned with the
// truth), plus half a window for the slow ends of a minimum-jerk turn. Over 20 seeds the worst
// seen is 0.42 s for the defaults (0.5 s allowed).
double boundary_tolerance(const DetectorOptions& o) {
  return o.edge_trim_s + 1.5 * o.window_s;
}

// Checks that every segment lies inside one true still interval and that every interval long
// enough to survive trimming has exactly one segment, with boundaries within tolerance.
void expect_matches_truth(const std::vector<Segment>& segments,
                          const std::vector<sim::StillInterval>& truth, const DetectorOptions& o,
                          double extra_tolerance_s = 0.0) {
  const double tol = boundary_tolerance(o) + extra_tolerance_s;
  const double slack = 0.02;  // one sample at 100 Hz and rounding
  for (const Segment& seg : segments) {
    bool inside = false;
    for (const sim::StillInterval& s : truth)
      inside |= seg.start_t_s >= s.start_t_s - slack && seg.end_t_s <= s.end_t_s + slack;
    EXPECT_TRUE(inside) << "segment " << seg.start_t_s << ".." << seg.end_t_s << " contains motion";
  }
  for (const sim::StillInterval& s : truth) {
    if (s.end_t_s - s.start_t_s < o.min_hold_s + 2.0 * tol)
      continue;  // may legitimately be dropped as too short
    int found = 0;
    for (const Segment& seg : segments) {
      if (seg.start_t_s < s.start_t_s - slack || seg.end_t_s > s.end_t_s + slack)
        continue;
      ++found;
      EXPECT_LE(seg.start_t_s - s.start_t_s, tol) << "late start in " << s.start_t_s;
      EXPECT_LE(s.end_t_s - seg.end_t_s, tol) << "early end in " << s.start_t_s;
    }
    EXPECT_EQ(found, 1) << "still interval " << s.start_t_s << ".." << s.end_t_s;
  }
}

sim::OperatorScript random_script(std::uint64_t seed, std::size_t poses, double hold_s = 3.0) {
  sim::OperatorScript script;
  script.poses = sim::random_poses(poses, seed, hold_s, 1.5, 30.0, 0.5);
  script.seed = seed;
  return script;
}

TEST(StaticDetector, FindsEverySimulatedHoldOnATable) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Session s = simulate(random_script(seed, 20));
    const std::vector<Segment> segments = detect(s.samples);
    EXPECT_EQ(segments.size(), s.truth.size()) << "seed " << seed;
    expect_matches_truth(segments, s.truth, {});
  }
}

TEST(StaticDetector, HandTremorStillCountsAsStatic) {
  sim::OperatorScript script = random_script(7, 20);
  script.motion = sim::MotionOptions::hand_held();
  const Session s = simulate(script);
  const std::vector<Segment> segments = detect(s.samples);
  EXPECT_EQ(segments.size(), s.truth.size());
  expect_matches_truth(segments, s.truth, {});
}

TEST(StaticDetector, HandHeldHoldsAfterAQuietTableStart) {
  // The daemon's usual session: the sensor lies on the table (the floor learns table noise),
  // then the operator picks it up; 5 mg of tremor on 3.5 mg of noise triples the variance.
  sim::OperatorScript table;
  table.poses = sim::poses_from_directions({Eigen::Vector3d::UnitZ()}, 60.0);
  std::vector<Sample> samples = simulate(table).samples;
  sim::OperatorScript hand = random_script(23, 20);
  hand.motion = sim::MotionOptions::hand_held();
  hand.motion.tremor_g = 0.005;
  sim::SamplingOptions later;
  later.t0_s = samples.back().t_s + 0.01;
  later.seed = 99;
  sim::SimulatedAccelerometer acc(sim::Operator(hand),
                                  sim::SensorModel(sim::random_mpu6050_error(23)), later);
  const std::vector<Sample> held = acc.generate_all();
  samples.insert(samples.end(), held.begin(), held.end());
  std::vector<sim::StillInterval> truth = acc.op().still_intervals();
  for (sim::StillInterval& s : truth) {
    s.start_t_s += later.t0_s;
    s.end_t_s += later.t0_s;
  }
  std::vector<Segment> segments = detect(samples);
  ASSERT_FALSE(segments.empty());
  EXPECT_LT(segments.front().end_t_s, later.t0_s);  // the table hold
  segments.erase(segments.begin());
  EXPECT_EQ(segments.size(), truth.size());
  // Tremor this strong sits near the threshold, so an edge block may fail: one more window.
  expect_matches_truth(segments, truth, {}, DetectorOptions{}.window_s);
}

TEST(StaticDetector, HandWobbleAtOneKilohertzStillCountsAsStatic) {
  // At 1 kHz block means are ten times more precise than at 100 Hz: the step test must not
  // mistake a hand's slow wobble (0.3 deg, ~1 deg/s) for motion.
  sim::OperatorScript script = random_script(17, 15);
  script.motion = sim::MotionOptions::hand_held();
  script.motion.wobble_deg = 0.3;
  sim::SamplingOptions rate;
  rate.rate_hz = 1000.0;
  sim::SimulatedAccelerometer acc(sim::Operator(script),
                                  sim::SensorModel(sim::random_mpu6050_error(17)), rate);
  const std::vector<Sample> samples = acc.generate_all();
  const std::vector<sim::StillInterval> truth = acc.op().still_intervals();
  const std::vector<Segment> segments = detect(samples);
  EXPECT_EQ(segments.size(), truth.size());
  expect_matches_truth(segments, truth, {});
}

TEST(StaticDetector, SlowTurnsAdmitOnlyNegligibleMotion) {
  // A 5 s turn settles so gently that its last moments look still; what gets in must be
  // within a fraction of a degree of the pose and leave |a| unbiased.
  sim::OperatorScript script = random_script(19, 15);
  for (sim::Pose& p : script.poses)
    p.turn_s = 5.0;
  script.motion.turn_peak_g = 0.02;
  sim::SimulatedAccelerometer acc(sim::Operator(script),
                                  sim::SensorModel(sim::random_mpu6050_error(19)));
  const std::vector<Sample> samples = acc.generate_all();
  const std::vector<Segment> segments = detect(samples);
  EXPECT_EQ(segments.size(), script.poses.size());
  for (const Segment& seg : segments) {
    // The hold this segment belongs to: the one containing its middle.
    const double mid = 0.5 * (seg.start_t_s + seg.end_t_s);
    const auto hold = std::find_if(
        acc.op().holds().begin(), acc.op().holds().end(),
        [mid](const sim::HoldTruth& h) { return mid >= h.start_t_s && mid <= h.end_t_s; });
    ASSERT_NE(hold, acc.op().holds().end());
    for (const double t : {seg.start_t_s, seg.end_t_s}) {
      const double cos_off = acc.op().nominal_up(t).dot(hold->up_sensor);
      EXPECT_GT(cos_off, std::cos(1.0 * std::numbers::pi / 180.0)) << "at " << t;
    }
    const double norm_g = acc.truth().apply(seg.mean).norm() / acc.truth().gravity_mps2;
    EXPECT_NEAR(norm_g, 1.0, 0.001);
  }
}

TEST(StaticDetector, SplitsAHoldAtAJolt) {
  sim::OperatorScript script = random_script(11, 12, 6.0);
  script.motion.jolt_probability = 1.0;
  const Session s = simulate(script);
  ASSERT_EQ(s.truth.size(), 24u);  // every hold split in two by its jolt
  const std::vector<Segment> segments = detect(s.samples);
  EXPECT_EQ(segments.size(), s.truth.size());
  expect_matches_truth(segments, s.truth, {});
}

TEST(StaticDetector, DropsJoltedHoldPartsThatAreTooShort) {
  sim::OperatorScript script;
  script.poses = sim::random_poses(12, 12, 2.0, 1.5, 30.0, 0.0);
  script.seed = 12;
  script.motion.jolt_probability = 1.0;
  script.motion.jolt_peak_g = 0.3;
  const Session s = simulate(script);
  ASSERT_EQ(s.truth.size(), 24u);
  StaticDetector d;
  std::vector<Segment> segments;
  for (const Sample& x : s.samples)
    if (auto seg = d.push(x))
      segments.push_back(*seg);
  if (auto seg = d.flush())
    segments.push_back(*seg);
  // A jolt at 35-65 % of a 2 s hold leaves halves of at most 1.3 s, under 1 s once both edges
  // are trimmed: every half is dropped as too short, and none may be kept across the jolt.
  EXPECT_TRUE(segments.empty());
  EXPECT_GE(d.counters().dropped_short, s.truth.size());
  // Without the jolts the same 2 s holds are all found.
  script.motion.jolt_probability = 0.0;
  EXPECT_EQ(detect(simulate(script).samples).size(), script.poses.size());
}

TEST(StaticDetector, NeedsNoInitialStillPeriod) {
  sim::OperatorScript script = random_script(5, 15);
  script.poses.front().hold_s = 0.1;  // the stream starts in the middle of a turn
  const Session s = simulate(script);
  const std::vector<Segment> segments = detect(s.samples);
  EXPECT_EQ(segments.size(), s.truth.size() - 1);
  expect_matches_truth(segments, s.truth, {});
}

TEST(StaticDetector, EstimatesTheNoiseFloorFromTheStream) {
  sim::SensorModelOptions sensor;
  sensor.noise_g = 0.0035;
  const Session s = simulate(random_script(3, 10), sensor);
  StaticDetector d;
  for (const Sample& x : s.samples)
    d.push(x);
  // The true per-axis noise in g is 3.5 mg times the sensor's sensitivity (within 3 %); the
  // estimate is the quietest second, so it lies a little below the truth.
  EXPECT_GT(d.noise_rms(), 0.7 * sensor.noise_g);
  EXPECT_LT(d.noise_rms(), 1.1 * sensor.noise_g);
}

TEST(StaticDetector, SameSegmentsInAnyUnits) {
  const Session s = simulate(random_script(21, 15));
  std::vector<Sample> scaled = s.samples;
  const Eigen::Vector3d offset(32768.0, 32100.0, 33500.0);
  for (Sample& x : scaled)
    x.v = x.v * 1000.0 + offset;
  const std::vector<Segment> a = detect(s.samples);
  const std::vector<Segment> b = detect(scaled);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first_index, b[i].first_index);
    EXPECT_EQ(a[i].count, b[i].count);
    EXPECT_LT((a[i].mean * 1000.0 + offset - b[i].mean).norm(), 1e-6);
    EXPECT_LT((a[i].variance * 1e6 - b[i].variance).norm(), 1e-6 * b[i].variance.norm());
  }
}

TEST(StaticDetector, ConfiguredThresholdReplacesTheEstimate) {
  const Session s = simulate(random_script(4, 10));
  DetectorOptions o;
  o.variance_threshold = 4.0 * 3.0 * 0.0035 * 0.0035;  // 4x the true noise variance (g^2)
  StaticDetector d(o);
  EXPECT_DOUBLE_EQ(d.noise_variance(), *o.variance_threshold / o.threshold_factor);
  const std::vector<Segment> segments = detect(s.samples, o);
  EXPECT_EQ(segments.size(), s.truth.size());
  expect_matches_truth(segments, s.truth, o);
}

TEST(StaticDetector, SegmentFieldsDescribeTheKeptSamples) {
  sim::OperatorScript script = random_script(8, 5);
  const Session s = simulate(script);
  const std::vector<Segment> segments = detect(s.samples);
  ASSERT_FALSE(segments.empty());
  for (const Segment& seg : segments) {
    ASSERT_LE(seg.first_index + seg.count, s.samples.size());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double temp = 0.0;
    for (std::size_t i = 0; i < seg.count; ++i) {
      mean += s.samples[seg.first_index + i].v;
      temp += s.samples[seg.first_index + i].temp_c;
    }
    mean /= static_cast<double>(seg.count);
    Eigen::Vector3d var = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < seg.count; ++i) {
      const Eigen::Vector3d d = s.samples[seg.first_index + i].v - mean;
      var += d.cwiseProduct(d);
    }
    var /= static_cast<double>(seg.count - 1);
    EXPECT_LT((seg.mean - mean).norm(), 1e-12);
    EXPECT_LT((seg.variance - var).norm(), 1e-9 * var.norm());
    EXPECT_NEAR(seg.temp_c, temp / static_cast<double>(seg.count), 1e-9);
    EXPECT_DOUBLE_EQ(seg.start_t_s, s.samples[seg.first_index].t_s);
    EXPECT_DOUBLE_EQ(seg.end_t_s, s.samples[seg.first_index + seg.count - 1].t_s);
    EXPECT_GE(seg.duration_s(), DetectorOptions{}.min_hold_s);
  }
}

TEST(StaticDetector, SkipsAndCountsBadSamples) {
  const Session s = simulate(random_script(9, 4));
  std::vector<Sample> bad = s.samples;
  bad[100].v[1] = std::numeric_limits<double>::quiet_NaN();
  bad[200].t_s = bad[199].t_s;  // time did not advance
  StaticDetector d;
  std::size_t found = 0;
  for (const Sample& x : bad)
    found += d.push(x) ? 1 : 0;
  found += d.flush() ? 1 : 0;
  EXPECT_EQ(d.counters().nonfinite, 1u);
  EXPECT_EQ(d.counters().time_backwards, 1u);
  EXPECT_EQ(d.counters().samples, bad.size() - 2);
  EXPECT_EQ(found, s.truth.size());
}

TEST(StaticDetector, AGapEndsTheHold) {
  sim::OperatorScript script;
  script.poses = sim::poses_from_directions({Eigen::Vector3d::UnitZ()}, 8.0);
  const Session s = simulate(script);
  std::vector<Sample> gapped = s.samples;
  for (std::size_t i = gapped.size() / 2; i < gapped.size(); ++i)
    gapped[i].t_s += 2.0;  // a two-second dropout in the middle
  StaticDetector d;
  std::vector<Segment> out;
  for (const Sample& x : gapped)
    if (auto seg = d.push(x))
      out.push_back(*seg);
  if (auto seg = d.flush())
    out.push_back(*seg);
  EXPECT_EQ(d.counters().gaps, 1u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_LT(out[0].end_t_s, gapped[gapped.size() / 2].t_s);
  EXPECT_GE(out[1].start_t_s, gapped[gapped.size() / 2].t_s);
}

TEST(StaticDetector, ProgressFollowsTheHold) {
  sim::OperatorScript script;
  script.poses =
      sim::poses_from_directions({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()}, 4.0, 2.0);
  sim::SimulatedAccelerometer acc(sim::Operator(script),
                                  sim::SensorModel(Calibration::nominal(InputUnits::kG)));
  StaticDetector d;
  double max_fraction = 0.0;
  bool still_during_turn = false;
  while (!acc.finished()) {
    const Sample x = acc.next();
    d.push(x);
    const HoldProgress p = d.progress();
    if (x.t_s > 3.0)  // well into the first hold
      max_fraction = std::max(max_fraction, p.fraction);
    if (x.t_s > 4.8 && x.t_s < 5.2)  // the fastest part of the turn
      still_during_turn |= p.still;
    EXPECT_LE(p.fraction, 1.0);
    EXPECT_LE(p.kept_s, p.still_s);
  }
  EXPECT_DOUBLE_EQ(max_fraction, 1.0);
  EXPECT_FALSE(still_during_turn);
}

TEST(StaticDetector, RejectsBadOptions) {
  DetectorOptions o;
  o.min_hold_s = 0.0;
  EXPECT_THROW(StaticDetector{o}, Error);
  o = {};
  o.window_s = -1.0;
  EXPECT_THROW(StaticDetector{o}, Error);
  o = {};
  o.edge_trim_s = 100.0;
  EXPECT_THROW(StaticDetector{o}, Error);
  o = {};
  o.variance_threshold = 0.0;
  EXPECT_THROW(StaticDetector{o}, Error);
}

TEST(StaticDetector, XsensRecordingHasAtLeastTheHoldsImuTkFinds) {
  if (!test::xsens_present())
    GTEST_SKIP() << test::xsens_dir() << " absent";
  const std::vector<Sample> samples = test::load_xsens_columns("xsens_acc.mat");
  ASSERT_GT(samples.size(), 50000u);
  const std::vector<Segment> segments = detect(samples);
  EXPECT_GE(segments.size(), 38u);  // IMU-TK: 38, and it needs the first 30-50 s still
  double previous_end = -1.0;
  for (const Segment& seg : segments) {
    EXPECT_GT(seg.start_t_s, previous_end);
    EXPECT_GE(seg.duration_s(), 1.0);
    previous_end = seg.end_t_s;
  }
  // The first 50 s are static: one segment covering most of it.
  ASSERT_FALSE(segments.empty());
  EXPECT_LT(segments.front().start_t_s, 1.0);
  EXPECT_GT(segments.front().end_t_s, 45.0);
}

}  // namespace
}  // namespace accelcal::calib
