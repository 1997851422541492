#include "sim/random.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace accelcal::sim {
namespace {

TEST(Random, SameSeedSameSequenceOtherSeedOther) {
  Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs |= x != c.next_u64();
  }
  EXPECT_TRUE(differs);
  EXPECT_NE(Random::derived(1, 0).next_u64(), Random::derived(1, 1).next_u64());
}

TEST(Random, MomentsOfTheDistributions) {
  Random r(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  Eigen::Vector3d sum_dir = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double x = r.normal();
    sn += x;
    sn2 += x * x;
    const Eigen::Vector3d d = r.unit_vector();
    ASSERT_NEAR(d.norm(), 1.0, 1e-12);
    sum_dir += d;
  }
  // Bounds are ~5 standard errors of each estimate.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sn / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_LT((sum_dir / n).norm(), 5 * std::sqrt(1.0 / 3 / n) * std::sqrt(3.0));
}

}  // namespace
}  // namespace accelcal::sim
