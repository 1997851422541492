// The orientation set: merging revisits, counting distinct orientations, the centre for raw
// units, and rejections.
#include "calib/orientation_set.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "accelcal/error.hpp"
#include "calib/static_detector.hpp"
#include "sim/simulated_accelerometer.hpp"
#include "xsens/xsens_recording.hpp"

namespace accelcal::calib {
namespace {

Segment make_segment(const Eigen::Vector3d& mean, std::size_t count, double var = 1e-5,
                     double t = 0.0, double temp_c = std::nan("")) {
  Segment s;
  s.mean = mean;
  s.count = count;
  s.variance = Eigen::Vector3d::Constant(var);
  s.start_t_s = t;
  s.end_t_s = t + static_cast<double>(count) / 100.0;
  s.temp_c = temp_c;
  return s;
}

Eigen::Vector3d tilted(const Eigen::Vector3d& v, double deg) {
  const Eigen::Vector3d axis = v.unitOrthogonal();
  return Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis) * v;
}

TEST(OrientationSet, MergesRevisitsWithSampleWeights) {
  OrientationSet set;
  EXPECT_TRUE(set.add(make_segment({0, 0, 1.00}, 100, 1e-5, 0.0, 25.0)));
  EXPECT_TRUE(set.add(make_segment({1.0, 0, 0}, 100)));
  EXPECT_FALSE(set.add(make_segment({0, 0, 1.03}, 300, 3e-5, 10.0, 27.0)));
  EXPECT_EQ(set.last_index(), 0u);
  ASSERT_EQ(set.size(), 2u);
  const Orientation& o = set.orientations()[0];
  EXPECT_EQ(o.samples, 400u);
  EXPECT_EQ(o.segments, 2u);
  EXPECT_NEAR(o.mean.z(), (1.00 * 100 + 1.03 * 300) / 400.0, 1e-12);
  // Pooled within-segment variance: degrees of freedom 99 and 299.
  EXPECT_NEAR(o.variance.x(), (1e-5 * 99 + 3e-5 * 299) / 398.0, 1e-15);
  EXPECT_NEAR(o.temp_c, (25.0 * 100 + 27.0 * 300) / 400.0, 1e-12);
  EXPECT_DOUBLE_EQ(o.first_t_s, 0.0);
  EXPECT_DOUBLE_EQ(o.last_t_s, 13.0);
}

TEST(OrientationSet, AngleThresholdDecidesWhatIsARevisit) {
  const Eigen::Vector3d up(0.3, -0.5, 0.8);
  OrientationSet set;  // 10 degrees
  set.add(make_segment(up, 100));
  EXPECT_FALSE(set.add(make_segment(tilted(up, 6.0), 100)));
  EXPECT_TRUE(set.add(make_segment(tilted(up, 25.0), 100)));
  EXPECT_EQ(set.size(), 2u);

  OrientationSetOptions narrow;
  narrow.max_angle_deg = 4.0;
  OrientationSet strict(narrow);
  strict.add(make_segment(up, 100));
  EXPECT_TRUE(strict.add(make_segment(tilted(up, 6.0), 100)));
}

TEST(OrientationSet, RejectionsSurviveReclusteringAndYieldToNewData) {
  OrientationSet set;
  set.add(make_segment({0, 0, 1}, 100));
  set.add(make_segment({0, 1, 0}, 100));
  set.reject(1, "residual 40 mg");
  EXPECT_TRUE(set.rejected(1));
  EXPECT_EQ(set.reject_reason(1), "residual 40 mg");
  EXPECT_EQ(set.accepted_count(), 1u);
  ASSERT_EQ(set.accepted().size(), 1u);
  set.set_centre(Eigen::Vector3d::Zero());  // re-clusters
  EXPECT_TRUE(set.rejected(1));
  set.add(make_segment({0, 1, 0.01}, 100));  // a fresh revisit
  EXPECT_FALSE(set.rejected(1));
  EXPECT_EQ(set.reject_reason(1), "");
  EXPECT_THROW(set.reject(5, "x"), Error);
  EXPECT_EQ(set.orientation_of(2), 1u);
  set.reject(0, "bad");
  EXPECT_EQ(set.accepted_indices(), std::vector<std::size_t>{1});
  set.clear_rejections();
  EXPECT_EQ(set.accepted_count(), 2u);
}

TEST(OrientationSet, RejectsBadOptionsAndIgnoresEmptySegments) {
  OrientationSetOptions o;
  o.max_angle_deg = 0.0;
  EXPECT_THROW(OrientationSet{o}, Error);
  o.max_angle_deg = 120.0;
  EXPECT_THROW(OrientationSet{o}, Error);
  OrientationSet set;
  EXPECT_FALSE(set.add(make_segment({0, 0, 1}, 0)));
  EXPECT_FALSE(set.add(make_segment({std::nan(""), 0, 1}, 10)));
  EXPECT_EQ(set.size(), 0u);
}

// A raw offset-binary session of 8 distinct poses, each visited twice: the automatic centre
// must find 8 orientations although |mean| is dominated by the 32768 offset.
TEST(OrientationSet, AutoCentreSeparatesPosesInRawCounts) {
  std::vector<Eigen::Vector3d> dirs = {{0, 0, 1}, {1, 0, 0},  {0, -1, 0}, {-1, 0, 0},
                                       {0, 1, 0}, {0, 0, -1}, {1, 1, 1},  {-1, 1, -1}};
  const std::size_t distinct = dirs.size();
  for (std::size_t i = 0; i < distinct; ++i)
    dirs.push_back(dirs[i]);
  sim::OperatorScript script;
  script.poses = sim::poses_from_directions(dirs, 3.0, 1.5);
  sim::SimulatedAccelerometer acc(sim::Operator(script),
                                  sim::SensorModel(sim::random_mpu6050_error(3, InputUnits::kRaw)));
  StaticDetector detector;
  OrientationSetOptions o;
  o.centre_mode = CentreMode::kAuto;
  OrientationSet set(o);
  std::size_t segments = 0;
  while (!acc.finished())
    if (auto seg = detector.push(acc.next())) {
      set.add(*seg);
      ++segments;
    }
  if (auto seg = detector.flush()) {
    set.add(*seg);
    ++segments;
  }
  EXPECT_EQ(segments, dirs.size());
  EXPECT_EQ(set.size(), distinct);
  // The estimated centre is the zero-g reading, close to the truth's bias.
  ASSERT_TRUE(set.centre().has_value());
  EXPECT_LT((*set.centre() - acc.truth().bias).norm(), 0.01 * 16384.0);
  for (const Orientation& orientation : set.orientations())
    EXPECT_EQ(orientation.segments, 2u);
  // Each revisit belongs to the same orientation as its first visit.
  ASSERT_EQ(set.segments().size(), dirs.size());
  for (std::size_t i = 0; i < distinct; ++i)
    EXPECT_EQ(set.orientation_of(i), set.orientation_of(i + distinct));
}

TEST(OrientationSet, GivenCentreAndReclustering) {
  // Readings around a centre of 100: seen from zero they all point the same way.
  const Eigen::Vector3d c = Eigen::Vector3d::Constant(100.0);
  OrientationSet set;
  set.add(make_segment(c + Eigen::Vector3d(0, 0, 1), 100));
  set.add(make_segment(c + Eigen::Vector3d(1, 0, 0), 100));
  set.add(make_segment(c + Eigen::Vector3d(0, -1, 0), 100));
  EXPECT_EQ(set.size(), 1u);
  set.set_centre(c);
  EXPECT_EQ(set.size(), 3u);
  EXPECT_LT((set.direction(1) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

// The xsens recording in raw offset-binary counts, with no centre given: its README counts
// "about 14 distinct directions" among its 38 holds.
TEST(OrientationSet, XsensRecordingHasAboutFourteenOrientations) {
  if (!test::xsens_present())
    GTEST_SKIP() << test::xsens_dir() << " absent";
  OrientationSetOptions o;
  o.centre_mode = CentreMode::kAuto;
  OrientationSet set(o);
  for (const Segment& seg : test::detect_holds(test::load_xsens_columns("xsens_acc.mat")))
    set.add(seg);
  EXPECT_GE(set.size(), 12u);
  EXPECT_LE(set.size(), 16u);
  // Every orientation lies on the sphere around the estimated centre (|g| is ~4060 counts).
  ASSERT_TRUE(set.centre().has_value());
  double r_min = 1e300, r_max = 0.0;
  for (const Orientation& orientation : set.orientations()) {
    const double r = (orientation.mean - *set.centre()).norm();
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
  }
  EXPECT_LT(r_max / r_min, 1.05);
}

}  // namespace
}  // namespace accelcal::calib
