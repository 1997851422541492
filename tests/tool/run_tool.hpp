// Runs the accelcal binary with arguments (and optional stdin) and captures its exit code,
// stdout and stderr; plus a scratch directory per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "calib/next_best.hpp"

namespace accelcal::tool::testing {

struct ToolRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class Scratch {
 public:
  Scratch() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "accelcal-tool-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::runtime_error("mkdtemp");
    dir_ = tmpl;
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

  // accelcal ARGS [< stdin_file]
  ToolRun run(const std::vector<std::string>& args, const std::string& stdin_file = "") const {
    std::string cmd = quote(ACCELCAL_BINARY);
    for (const auto& a : args)
      cmd += " " + quote(a);
    const auto out = dir_ / "stdout", err = dir_ / "stderr";
    cmd += " >" + quote(out.string()) + " 2>" + quote(err.string());
    if (!stdin_file.empty())
      cmd += " <" + quote(stdin_file);
    const int status = std::system(cmd.c_str());
    ToolRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

 private:
  std::filesystem::path dir_;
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
