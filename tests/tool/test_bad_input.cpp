// Every bad input of issue 2 through the real binary: exit 2 with a message naming the file and
// the line and column (or the field), exit 3 with the reason when no calibration is acceptable.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "io/calibration_json.hpp"
#include "run_tool.hpp"

namespace accelcal::tool::testing {
namespace {

// A valid recording of `poses` random poses, as text.
std::string session(const Scratch& s, const std::string& poses = "12") {
  const auto path = s / "good.csv";
  const ToolRun r = s.run({"simulate", "--seed", "3", "--poses", poses, "-o", path.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return slurp(path);
}

// The text with line `n` (1-based) replaced.
std::string replace_line(const std::string& text, std::size_t n, const std::string& line) {
  std::istringstream in(text);
  std::string out, l;
  for (std::size_t i = 1; std::getline(in, l); ++i)
    out += (i == n ? line : l) + "\n";
  return out;
}

void expect_bad_input(const Scratch& s, const std::string& text, const std::string& place,
                      const std::string& what) {
  const auto path = s / "bad.csv";
  spit(path, text);
  const ToolRun r = s.run({"solve", path.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(path.string() + place), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(ToolBadInput, EmptyInput) {
  Scratch s;
  expect_bad_input(s, "", ": ", "no samples");
  expect_bad_input(s, "# nothing\nt,ax,ay,az\n", ": ", "no samples");
}

TEST(ToolBadInput, NaNAndInfinityNameLineAndColumn) {
  Scratch s;
  const std::string good = session(s);
  // Line 10 of the simulated file: "t,ax,ay,az,temp" numbers; put NaN in the y column.
  expect_bad_input(s, replace_line(good, 10, "0.07,0.1,nan,0.9,25"), ":10:10: ", "finite");
  expect_bad_input(s, replace_line(good, 11, "0.08,inf,0.1,0.9,25"), ":11:6: ", "finite");
}

TEST(ToolBadInput, TimeGoingBackwards) {
  Scratch s;
  expect_bad_input(s, replace_line(session(s), 12, "0.0,0.1,0.2,0.9,25"),
                   ":12:1: ", "time goes backwards");
}

TEST(ToolBadInput, WrongColumnCount) {
  Scratch s;
  const std::string good = session(s);
  expect_bad_input(s, replace_line(good, 20, "0.17,0.1,0.2,0.9"), ":20:17: ", "too few columns");
  expect_bad_input(s, replace_line(good, 21, "0.18,0.1,0.2,0.9,25,7"),
                   ":21:21: ", "too many columns");
}

TEST(ToolBadInput, NonNumericField) {
  Scratch s;
  expect_bad_input(s, replace_line(session(s), 30, "0.27,0.1,zero,0.9,25"),
                   ":30:10: ", "expected a number, got 'zero'");
}

TEST(ToolBadInput, ConstantData) {
  Scratch s;
  std::string text;
  for (int i = 0; i < 1000; ++i)
    text += std::to_string(i * 0.01) + " 0.01 -0.02 0.98\n";
  expect_bad_input(s, text, ": ", "constant data");
  std::string dead_axis;
  for (int i = 0; i < 1000; ++i)
    dead_axis += std::to_string(i * 0.01) + " " + std::to_string(0.01 * (i % 7)) + " 0 0.98\n";
  expect_bad_input(s, dead_axis, ": ", "axis y is constant");
}

TEST(ToolBadInput, SaturatedAxis) {
  Scratch s;
  // A sensor whose z offset (1.5 g) pushes +z-up readings past the +-2 g range.
  Calibration truth = Calibration::nominal(InputUnits::kG);
  truth.bias = Eigen::Vector3d(0.0, 0.0, 1.5);
  spit(s / "truth.json", io::calibration_to_text(truth));
  spit(s / "poses.txt", "0 0 1\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n0 0 -1\n");
  const ToolRun sim = s.run({"simulate", "--truth", (s / "truth.json").string(), "--poses",
                             (s / "poses.txt").string(), "-o", (s / "sat.csv").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  EXPECT_NE(sim.err.find("saturated"), std::string::npos) << sim.err;
  const ToolRun r = s.run({"solve", (s / "sat.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("axis z saturates"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((s / "sat.csv").string() + ":"), std::string::npos) << r.err;
}

TEST(ToolBadInput, TooFewOrientationsIsRejectedWithExit3) {
  Scratch s;
  const auto path = s / "two.csv";
  spit(path, session(s, "2"));
  const ToolRun r = s.run({"solve", path.string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no acceptable calibration"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("orientations"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  // --emit-rejected still prints it (for reports), with the same exit code.
  const ToolRun e = s.run({"solve", "--emit-rejected", path.string()});
  EXPECT_EQ(e.exit_code, 3);
  EXPECT_NO_THROW(io::parse_calibration(e.out, "stdout"));
}

TEST(ToolBadInput, BadOptionsAndMissingFiles) {
  Scratch s;
  spit(s / "in.csv", session(s));
  EXPECT_EQ(s.run({"solve", "--model", "affine", (s / "in.csv").string()}).exit_code, 2);
  EXPECT_EQ(s.run({"solve", "--units", "volts", (s / "in.csv").string()}).exit_code, 2);
  EXPECT_EQ(s.run({"solve", "--gravity", "1.0", (s / "in.csv").string()}).exit_code, 2);
  EXPECT_EQ(s.run({"solve", "--latitude", "95", (s / "in.csv").string()}).exit_code, 2);
  const ToolRun missing = s.run({"solve", (s / "absent.csv").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("absent.csv"), std::string::npos) << missing.err;
}

TEST(ToolBadInput, ApplyWithACorruptCalibrationNamesTheField) {
  Scratch s;
  spit(s / "in.csv", session(s));
  std::string text = io::calibration_to_text(Calibration::nominal(InputUnits::kG));
  const auto at = text.find("\"bias\": [");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "\"bias\": [\"x\", ");
  spit(s / "cal.json", text);
  const ToolRun r =
      s.run({"apply", "--calibration", (s / "cal.json").string(), (s / "in.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((s / "cal.json").string() + ": field 'bias'"), std::string::npos) << r.err;
}

TEST(ToolBadInput, SpecialFilesAreRefusedByTypeWithExit2) {
  Scratch s;
  ToolRun r = s.run({"solve", "/dev/zero"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/dev/zero: is a character device, not a regular file"), std::string::npos)
      << r.err;
  const auto fifo = s / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = s.run({"solve", fifo.string()});  // would block for ever if opened for reading
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a FIFO"), std::string::npos) << r.err;
  spit(s / "in.csv", session(s));
  r = s.run({"apply", "--calibration", "/dev/zero", (s / "in.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = s.run({"simulate", "--poses", s.path().string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

TEST(ToolBadInput, InputsBeyondTheirLimitAreRefusedWithExit2NamingTheLimit) {
  Scratch s;
  // Sparse files: the size is what counts, nothing is read.
  const auto big = s / "big.csv";
  spit(big, "");
  std::filesystem::resize_file(big, (std::uintmax_t{256} << 20) + 1);
  ToolRun r = s.run({"solve", big.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("larger than the limit of 268435456 bytes"), std::string::npos) << r.err;
  r = s.run({"solve", "-"}, big.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("<stdin>: larger than the limit of 268435456 bytes"), std::string::npos)
      << r.err;
  const auto poses = s / "poses.txt";
  spit(poses, "");
  std::filesystem::resize_file(poses, (std::uintmax_t{1} << 20) + 1);
  r = s.run({"simulate", "--poses", poses.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("larger than the limit of 1048576 bytes"), std::string::npos) << r.err;
}

TEST(ToolBadInput, SimulateDurationIsBounded) {
  Scratch s;
  ToolRun r = s.run({"simulate", "--hold", "1e9"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--hold: expected (0, 3600] s"), std::string::npos) << r.err;
  r = s.run({"simulate", "--poses", "10000", "--hold", "3600", "--rate", "1000"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("exceed the limit of 10000000 per run"), std::string::npos) << r.err;
  spit(s / "poses.txt", "0 0 1 5000\n");
  r = s.run({"simulate", "--poses", (s / "poses.txt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(":1:1: hold time must be in (0, 3600] s"), std::string::npos) << r.err;
}

TEST(ToolBadInput, ApplyLeavesOutAndCountsReadingsWhoseCorrectionIsNotFinite) {
  Scratch s;
  spit(s / "cal.json", io::calibration_to_text(Calibration::nominal(InputUnits::kG)));
  spit(s / "in.csv", "t,ax,ay,az\n0.00,0,0,1\n0.01,1e308,0,1\n0.02,0,0,1\n");
  const ToolRun r =
      s.run({"apply", "--calibration", (s / "cal.json").string(), (s / "in.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((s / "in.csv").string() + ":3: 1 of 3 samples left out"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.02"), std::string::npos) << "the good samples are written: " << r.out;
}

}  // namespace
}  // namespace accelcal::tool::testing
