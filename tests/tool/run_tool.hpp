// Runs the accelcal binary with arguments (and optional stdin) in a scratch directory per test
// and captures its exit code, stdout and stderr (tests/common does the work).
#pragma once

#include <Eigen/LU>
#include <cmath>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "calib/next_best.hpp"
#include "common/files.hpp"
#include "common/run_program.hpp"
#include "common/temp_dir.hpp"

namespace accelcal::tool::testing {

// exit_code, out (stdout), err (stderr) of one run.
using ToolRun = test::ProgramRun;
using test::slurp;
using test::spit;

// A scratch directory per test that runs the tool.
class Scratch : public test::TempDir {
 public:
  Scratch() : TempDir("accelcal-tool") {}

  // accelcal ARGS [< stdin_file]
  ToolRun run(const std::vector<std::string>& args, const std::string& stdin_file = "") const {
    std::vector<std::string> argv{ACCELCAL_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    test::RunOptions options;
    options.stdin_file = stdin_file;
    return test::run_program(argv, options);
  }
};

// RMS over the sphere of |a_est - a_true| in mg (see `accelcal solve --truth`).
inline double error_over_sphere_mg(const Calibration& est, const Calibration& truth) {
  const Eigen::Matrix3d inv = truth.matrix.inverse();
  const auto dirs = calib::fibonacci_sphere(1000);
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& u : dirs) {
    const Eigen::Vector3d a = truth.gravity_mps2 * u;
    sum_sq += (est.apply(inv * a + truth.bias) - a).squaredNorm();
  }
  return 1000.0 * std::sqrt(sum_sq / static_cast<double>(dirs.size())) / truth.gravity_mps2;
}

}  // namespace accelcal::tool::testing
