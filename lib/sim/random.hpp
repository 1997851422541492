// A small, seedable random source whose sequence is the same on every platform and standard
// library (std::normal_distribution is not), so a simulated session is reproducible from its
// seed alone: tests, benchmarks and `accelcal simulate --seed N` all see the same stream.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace accelcal::sim {

// xoshiro256** seeded through splitmix64; normals by the Marsaglia polar method.
class Random {
 public:
  explicit Random(std::uint64_t seed = 1);

  std::uint64_t next_u64();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();                       // N(0, 1)
  Eigen::Vector3d normal3();             // three independent N(0, 1)
  Eigen::Vector3d unit_vector();         // uniform on the unit sphere

  // An independent stream derived from this seed and a tag (e.g. the hold index), so adding a
  // pose never changes the randomness of the others.
  static Random derived(std::uint64_t seed, std::uint64_t tag);

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace accelcal::sim
