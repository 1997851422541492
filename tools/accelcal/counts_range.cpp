#include "counts_range.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "io/format_error.hpp"

namespace accelcal::tool {

namespace {

constexpr std::array<int, 4> kRanges{2, 4, 8, 16};
// A still MPU6050 reads 1 g within its tolerances (3 % scale, 80 mg offset: about 11 %); the
// ranges differ by a factor 2, so 25 % tells a wrong range from a poor chip unambiguously.
constexpr double kRestTolerance = 0.25;
constexpr double kDefaultCountsPerG = 16384.0;  // the solver's default: +-2 g

std::string describe(double counts_per_g) {
  for (int r : kRanges) {
    if (counts_per_g == mpu6050_counts_per_g(r))
      return fmt::format("{:g} counts per g, +-{} g", counts_per_g, r);
  }
  return fmt::format("{:g} counts per g", counts_per_g);
}

}  // namespace

double mpu6050_counts_per_g(int range_g) {
  return 32768.0 / range_g;
}

CountsScale counts_scale(InputUnits units, std::optional<int> range_g,
                         std::optional<double> counts_per_g) {
  const bool has_counts = units == InputUnits::kCounts || units == InputUnits::kRaw;
  if ((range_g || counts_per_g) && !has_counts) {
    throw io::FormatError(
        range_g ? "--range-g" : "--counts-per-g", "",
        fmt::format("applies to --units counts or raw; the samples are in {}", to_string(units)));
  }
  CountsScale s;
  if (range_g) {
    if (std::find(kRanges.begin(), kRanges.end(), *range_g) == kRanges.end())
      throw io::FormatError("--range-g", "",
                            fmt::format("expected 2, 4, 8 or 16 (g), got {}", *range_g));
    s.range_g = *range_g;
    s.counts_per_g = mpu6050_counts_per_g(*range_g);
    s.origin = fmt::format("--range-g {}", *range_g);
  } else if (counts_per_g) {
    if (!std::isfinite(*counts_per_g) || !(*counts_per_g > 0.0))
      throw io::FormatError("--counts-per-g", "",
                            fmt::format("expected a positive number, got {}", *counts_per_g));
    s.counts_per_g = *counts_per_g;
    for (int r : kRanges) {
      if (*counts_per_g == mpu6050_counts_per_g(r))
        s.range_g = r;
    }
    s.origin = fmt::format("--counts-per-g {:g}", *counts_per_g);
  } else if (units == InputUnits::kCounts) {
    s.counts_per_g = kDefaultCountsPerG;
    s.range_g = 2;
    s.origin = "assumed +-2 g; say --range-g";
  }
  return s;
}

void require_rest_fits_range(const io::SampleFile& file, InputUnits units,
                             const std::vector<Segment>& holds, const CountsScale& scale) {
  if (units != InputUnits::kCounts || holds.empty() || !(scale.counts_per_g > 0.0))
    return;
  std::vector<double> norms;
  for (const Segment& h : holds)
    norms.push_back(h.mean.norm());
  std::vector<double> sorted = norms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::string fits;
  for (int r : kRanges) {
    if (std::abs(median / mpu6050_counts_per_g(r) - 1.0) <= kRestTolerance)
      fits = fmt::format("; the holds fit +-{} g ({:g} counts per g): say --range-g {}", r,
                         mpu6050_counts_per_g(r), r);
  }
  for (std::size_t i = 0; i < holds.size(); ++i) {
    const double g = norms[i] / scale.counts_per_g;
    if (std::abs(g - 1.0) <= kRestTolerance)
      continue;
    const auto first = static_cast<std::size_t>(holds[i].first_index);
    const auto last = std::min(file.lines.size() - 1, first + holds[i].count - 1);
    throw io::FormatError(
        file.source, file.lines[first], 0,
        fmt::format("the still hold from line {} to {} reads |a| = {:.0f} counts = {:.3f} g at "
                    "{} ({}); a sensor at rest reads 1 g, so the recording was not made at that "
                    "range{}",
                    file.lines[first], file.lines[last], norms[i], g, describe(scale.counts_per_g),
                    scale.origin, fits));
  }
}

}  // namespace accelcal::tool
