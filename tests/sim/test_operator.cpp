#include "sim/operator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "accelcal/error.hpp"

namespace accelcal::sim {
namespace {

OperatorScript faces_script() {
  OperatorScript s;
  s.poses = six_face_poses(3.0, 1.5);
  return s;
}

TEST(Operator, HoldsFollowTheScript) {
  const Operator op(faces_script());
  ASSERT_EQ(op.holds().size(), 6u);
  double t = 0.0;
  for (std::size_t i = 0; i < 6; ++i) {
    const HoldTruth& h = op.holds()[i];
    EXPECT_DOUBLE_EQ(h.start_t_s, t);
    EXPECT_DOUBLE_EQ(h.end_t_s, t + 3.0);
    t += 3.0 + 1.5;
    // On a table the specific force during a hold is exactly the pose's up direction.
    const double mid = 0.5 * (h.start_t_s + h.end_t_s);
    EXPECT_LT((op.specific_force_g(mid) - h.up_sensor).norm(), 1e-12);
    EXPECT_TRUE(op.is_still(mid));
  }
  EXPECT_DOUBLE_EQ(op.end_t_s(), 6 * 3.0 + 5 * 1.5);
  EXPECT_FALSE(op.finished(op.end_t_s() - 0.01));
  EXPECT_TRUE(op.finished(op.end_t_s()));
  EXPECT_FALSE(op.is_still(3.75));  // mid-turn
}

TEST(Operator, TurnsAreSmoothAndMove) {
  const Operator op(faces_script());
  Eigen::Vector3d previous = op.specific_force_g(0.0);
  double max_step = 0.0, max_dev = 0.0;
  for (double t = 0.001; t < op.end_t_s(); t += 0.001) {
    const Eigen::Vector3d f = op.specific_force_g(t);
    max_step = std::max(max_step, (f - previous).norm());
    max_dev = std::max(max_dev, std::abs(f.norm() - 1.0));
    previous = f;
  }
  // 180-degree turns in 1.5 s with a 0.15 g push: no jumps, but real motion.
  EXPECT_LT(max_step, 0.01);
  EXPECT_GT(max_dev, 0.05);
}

TEST(Operator, TremorHasTheRequestedRms) {
  OperatorScript s;
  s.poses = poses_from_directions({Eigen::Vector3d::UnitZ()}, 60.0);
  s.motion = MotionOptions::hand_held();
  s.motion.wobble_deg = 0.0;
  const Operator op(s);
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  int n = 0;
  for (double t = 0.0; t < 60.0; t += 0.01, ++n) {
    const Eigen::Vector3d d = op.specific_force_g(t) - Eigen::Vector3d::UnitZ();
    sum_sq += d.cwiseProduct(d);
  }
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(std::sqrt(sum_sq[axis] / n), s.motion.tremor_g, 0.15 * s.motion.tremor_g);
}

TEST(Operator, JoltsSplitHoldsIntoTwoStillIntervals) {
  OperatorScript s = faces_script();
  s.motion.jolt_probability = 1.0;
  const Operator op(s);
  const std::vector<StillInterval> still = op.still_intervals();
  ASSERT_EQ(still.size(), 12u);
  for (const HoldTruth& h : op.holds()) {
    ASSERT_TRUE(h.jolt_t_s.has_value());
    EXPECT_GT(*h.jolt_t_s, h.start_t_s);
    EXPECT_LT(*h.jolt_t_s, h.end_t_s);
    const double angle = std::acos(std::clamp(h.up_sensor.dot(h.up_after_jolt), -1.0, 1.0));
    EXPECT_NEAR(angle * 180.0 / std::numbers::pi, s.motion.jolt_tilt_deg, 1e-9);
    const double during = *h.jolt_t_s + 0.5 * s.motion.jolt_duration_s;
    EXPECT_GT((op.specific_force_g(during) - op.nominal_up(during)).norm(), 0.4);
    EXPECT_FALSE(op.is_still(during));
  }
}

TEST(Operator, TemperatureWarmsUpMonotonically) {
  const Operator op(faces_script());
  const TemperatureProfile m = MotionOptions{}.temperature;
  EXPECT_DOUBLE_EQ(op.temperature_c(0.0), m.start_c);
  double previous = op.temperature_c(0.0);
  for (double t = 1.0; t < 2000.0; t += 1.0) {
    const double temp = op.temperature_c(t);
    EXPECT_GT(temp, previous);
    EXPECT_LT(temp, m.end_c);
    previous = temp;
  }
  EXPECT_NEAR(previous, m.end_c, 0.01);
}

TEST(TemperatureProfile, ConstantRampAndWarmUp) {
  const TemperatureProfile constant = TemperatureProfile::constant(40.0);
  EXPECT_EQ(constant.at(0.0), 40.0);
  EXPECT_EQ(constant.at(1e5), 40.0);
  const TemperatureProfile ramp{TemperatureShape::kRamp, 20.0, 40.0, 300.0, 100.0};
  EXPECT_DOUBLE_EQ(ramp.at(-1.0), 20.0);
  EXPECT_DOUBLE_EQ(ramp.at(25.0), 25.0);
  EXPECT_DOUBLE_EQ(ramp.at(100.0), 40.0);
  EXPECT_DOUBLE_EQ(ramp.at(500.0), 40.0);
  const TemperatureProfile warm{TemperatureShape::kWarmUp, 20.0, 40.0, 100.0, 600.0};
  EXPECT_NEAR(warm.at(100.0), 20.0 + 20.0 * (1.0 - std::exp(-1.0)), 1e-12);
  for (const char* name : {"constant", "ramp", "warm-up"})
    EXPECT_STREQ(to_string(*temperature_shape_from_string(name)), name);
  EXPECT_FALSE(temperature_shape_from_string("sine").has_value());
}

TEST(TemperatureProfile, OutOfRangeIsRefusedNamingTheField) {
  TemperatureProfile p;
  p.end_c = 120.0;
  try {
    p.validate("sim.temperature");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sim.temperature.end_c"), std::string::npos) << e.what();
  }
  p.end_c = std::nan("");
  EXPECT_THROW(p.validate("x"), Error);
  p = TemperatureProfile{};
  p.tau_s = 0.0;
  EXPECT_THROW(p.validate("x"), Error);
}

// Closed loop from one flat pose held 2 s; with `lift_s` the lift after each hold.
OperatorScript closed_loop_script(double lift_s = 0.0) {
  OperatorScript s;
  s.poses = poses_from_directions({Eigen::Vector3d::UnitZ()}, 2.0);
  s.closed_loop = true;
  s.max_duration_s = 30.0;
  s.lift_s = lift_s;
  return s;
}

TEST(Operator, ClosedLoopHoldsTheRequestedPose) {
  const OperatorScript s = closed_loop_script();
  Operator op(s);
  EXPECT_TRUE(std::isinf(op.holds().back().end_t_s));
  EXPECT_LT((op.specific_force_g(10.0) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // waits
  const Eigen::Vector3d wanted = Eigen::Vector3d(1, -1, 0.5).normalized();
  ASSERT_TRUE(op.request_pose(wanted, 10.0));
  ASSERT_EQ(op.holds().size(), 2u);
  EXPECT_DOUBLE_EQ(op.holds()[0].end_t_s, 10.0 + s.reaction_s);
  EXPECT_DOUBLE_EQ(op.holds()[1].start_t_s, 10.0 + s.reaction_s + s.request_turn_s);
  EXPECT_LT((op.specific_force_g(15.0) - wanted).norm(), 1e-12);
  EXPECT_FALSE(op.finished(29.0));
  EXPECT_TRUE(op.finished(30.0));

  OperatorScript open = s;
  open.closed_loop = false;
  Operator open_op(open);
  EXPECT_FALSE(open_op.request_pose(wanted, 1.0));
}

// With lift_s the operator ends each open-ended hold by picking the sensor up (motion without
// a turn), then holds the same pose still until asked: what lets a guide answer before the turn.
TEST(Operator, ClosedLoopWithALiftWaitsStillInThePoseForTheRequest) {
  OperatorScript s = closed_loop_script(0.6);
  Operator op(s);
  ASSERT_EQ(op.holds().size(), 2u);
  const HoldTruth& held = op.holds()[0];
  const HoldTruth& waiting = op.holds()[1];
  EXPECT_DOUBLE_EQ(held.end_t_s, 2.0);
  EXPECT_DOUBLE_EQ(waiting.start_t_s, 2.0 + s.lift_s);
  EXPECT_TRUE(std::isinf(waiting.end_t_s));
  EXPECT_EQ(waiting.up_sensor, held.up_sensor);
  // The lift moves the sensor (the hand's push) without turning it, and is not still.
  const double mid_lift = 2.0 + 0.25 * s.lift_s;
  EXPECT_GT((op.specific_force_g(mid_lift) - Eigen::Vector3d::UnitZ()).norm(), 0.1);
  EXPECT_LT((op.nominal_up(mid_lift) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_FALSE(op.is_still(mid_lift));
  EXPECT_FALSE(op.waiting_for_request(1.9));
  EXPECT_TRUE(op.waiting_for_request(mid_lift));
  EXPECT_TRUE(op.waiting_for_request(20.0));
  EXPECT_TRUE(op.is_still(20.0));
  EXPECT_LT((op.specific_force_g(20.0) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);

  // A request ends the wait: turn, hold the requested pose, lift, wait again.
  const Eigen::Vector3d wanted = Eigen::Vector3d(1, -1, 0.5).normalized();
  ASSERT_TRUE(op.request_pose(wanted, 20.0));
  ASSERT_EQ(op.holds().size(), 4u);
  EXPECT_DOUBLE_EQ(op.holds()[1].end_t_s, 20.0 + s.reaction_s);
  const double start = 20.0 + s.reaction_s + s.request_turn_s;
  EXPECT_DOUBLE_EQ(op.holds()[2].start_t_s, start);
  EXPECT_DOUBLE_EQ(op.holds()[2].end_t_s, start + s.request_hold_s);
  EXPECT_DOUBLE_EQ(op.holds()[3].start_t_s, start + s.request_hold_s + s.lift_s);
  EXPECT_LT((op.specific_force_g(start + 1.0) - wanted).norm(), 1e-12);
  EXPECT_FALSE(op.waiting_for_request(start + 1.0));
  EXPECT_TRUE(op.waiting_for_request(start + s.request_hold_s + 0.1));
  EXPECT_LT((op.specific_force_g(start + 5.0) - wanted).norm(), 1e-12);

  // A request that comes during the lift (even with no reaction time) lets the lift finish.
  OperatorScript quick = s;
  quick.reaction_s = 0.0;
  Operator early(quick);
  ASSERT_TRUE(early.request_pose(wanted, mid_lift));
  EXPECT_DOUBLE_EQ(early.holds()[1].end_t_s, 2.0 + s.lift_s);

  // Without a lift there is no waiting hold (the behaviour above).
  s.lift_s = 0.0;
  EXPECT_FALSE(Operator(s).waiting_for_request(20.0));
}

// A carrier limited to 15 degrees of tilt holds each pose beyond it at the nearest reachable
// one: its resting up turned 15 degrees toward the pose (scripted and requested alike).
TEST(Operator, ATiltLimitedCarrierHoldsTheNearestReachablePose) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  OperatorScript s = closed_loop_script();
  s.poses = poses_from_directions(
      {Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 0, 0.3), Eigen::Vector3d(0.1, 0.1, 1.0)});
  s.max_tilt_deg = 15.0;
  Operator op(s);
  ASSERT_EQ(op.holds().size(), 3u);
  EXPECT_LT((op.holds()[0].up_sensor - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // (1, 0, 0.3) is 73 degrees from +Z: held at 15 degrees toward +X.
  const Eigen::Vector3d edge(std::sin(15.0 * kDeg), 0.0, std::cos(15.0 * kDeg));
  EXPECT_LT((op.holds()[1].up_sensor - edge).norm(), 1e-12);
  // 8 degrees from +Z: reachable, held as asked.
  EXPECT_LT((op.holds()[2].up_sensor - Eigen::Vector3d(0.1, 0.1, 1.0).normalized()).norm(), 1e-12);
  // Requests too, even one opposite the resting up (any direction 15 degrees off it).
  ASSERT_TRUE(op.request_pose(-Eigen::Vector3d::UnitY(), 20.0));
  EXPECT_LT((op.holds().back().up_sensor -
             Eigen::Vector3d(0, -std::sin(15.0 * kDeg), std::cos(15.0 * kDeg)))
                .norm(),
            1e-12);
  ASSERT_TRUE(op.request_pose(-Eigen::Vector3d::UnitZ(), 40.0));
  EXPECT_NEAR(op.holds().back().up_sensor.dot(Eigen::Vector3d::UnitZ()), std::cos(15.0 * kDeg),
              1e-12);
  // Without a limit every direction is held as asked.
  s.max_tilt_deg = 0.0;
  EXPECT_LT((Operator(s).holds()[1].up_sensor - Eigen::Vector3d(1, 0, 0.3).normalized()).norm(),
            1e-12);
  s.max_tilt_deg = -1.0;
  EXPECT_THROW(Operator{s}, Error);
}

TEST(Operator, RejectsBadScripts) {
  EXPECT_THROW(Operator(OperatorScript{}), Error);
  OperatorScript s = faces_script();
  s.poses[2].hold_s = 0.0;
  EXPECT_THROW(Operator{s}, Error);
  s = faces_script();
  s.poses[1].up_sensor = Eigen::Vector3d::Zero();
  EXPECT_THROW(Operator{s}, Error);
  EXPECT_THROW(poses_from_directions({Eigen::Vector3d::Zero()}), Error);
}

TEST(Script, RandomPosesAreSeparatedAndDeterministic) {
  const std::vector<Pose> a = random_poses(50, 9, 3.0, 1.5, 30.0, 0.5);
  const std::vector<Pose> b = random_poses(50, 9, 3.0, 1.5, 30.0, 0.5);
  ASSERT_EQ(a.size(), 50u);
  const double min_cos = std::cos(30.0 * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].up_sensor, b[i].up_sensor);
    EXPECT_NEAR(a[i].up_sensor.norm(), 1.0, 1e-12);
    EXPECT_GE(a[i].hold_s, 2.5);
    EXPECT_LE(a[i].hold_s, 3.5);
    if (i > 0) {
      EXPECT_LE(a[i].up_sensor.dot(a[i - 1].up_sensor), min_cos);
    }
  }
}

}  // namespace
}  // namespace accelcal::sim
