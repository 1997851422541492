// The chip's full-scale range for `accelcal solve --units counts` (and raw): what one g reads in
// counts (--range-g 2|4|8|16 or --counts-per-g N), and the check that a still hold fits it (a
// sensor at rest reads 1 g, so a recording made at another range than the one stated reads 2,
// 4 or 8 times too much or too little, and is refused before the solver sees it).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/segment.hpp"
#include "io/sample_reader.hpp"

namespace accelcal::tool {

// Counts per g of the MPU6050 at a full-scale range (2, 4, 8, 16 g): 32768 / range.
double mpu6050_counts_per_g(int range_g);

struct CountsScale {
  double counts_per_g = 0.0;  // 0: the solver's default (infer for raw)
  int range_g = 0;            // the matching MPU6050 range, 0 when none matches
  std::string origin;         // "--range-g 8", "--counts-per-g 4000", "assumed +-2 g ..."
};

// From the options (at most one given; nullopt = not given). Throws io::FormatError naming the
// option for a range other than 2/4/8/16, a scale that is not a positive finite number, or
// either with units that have no counts (g, mps2).
CountsScale counts_scale(InputUnits units, std::optional<int> range_g,
                         std::optional<double> counts_per_g);

// For two's-complement counts (centred on zero): every hold's |mean| must be 1 g within 25 %
// at `scale`, else io::FormatError at the hold's first line, saying what it reads in g and which
// range the holds do fit, if any. Other units are not checked (raw has no known zero).
void require_rest_fits_range(const io::SampleFile& file, InputUnits units,
                             const std::vector<Segment>& holds, const CountsScale& scale);

}  // namespace accelcal::tool
