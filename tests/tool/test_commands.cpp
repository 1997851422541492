// segments, apply and simulate through the real binary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/calibration_file.hpp"
#include "io/sample_reader.hpp"
#include "run_tool.hpp"

namespace accelcal::tool::testing {
namespace {

TEST(ToolSimulate, WritesTheTruthInTheCalibrationSchemaAndIsReproducible) {
  Scratch s;
  const auto a = s / "a.csv", b = s / "b.csv";
  ASSERT_EQ(
      s.run({"simulate", "--seed", "21", "--truth-out", (s / "t.json").string(), "-o", a.string()})
          .exit_code,
      0);
  ASSERT_EQ(s.run({"simulate", "--seed", "21", "-o", b.string()}).exit_code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  const Calibration truth = io::load_calibration(s / "t.json");
  EXPECT_EQ(truth.sensor.kind, "sim");
  // A random error within the datasheet tolerances: scale within 3 %, offset within 80 mg.
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(truth.matrix(axis, axis) / truth.gravity_mps2, 1.0, 0.035);
    EXPECT_LT(std::abs(truth.bias[axis]), 0.081);
  }
  const io::SampleFile f = io::read_samples(a.string());
  EXPECT_EQ(f.units, InputUnits::kG);
  EXPECT_TRUE(f.has_temperature);
  EXPECT_NEAR(f.samples[1].t_s - f.samples[0].t_s, 0.01, 1e-12);
  const ToolRun other = s.run({"simulate", "--seed", "22", "-o", b.string()});
  EXPECT_NE(slurp(a), slurp(b));
}

TEST(ToolSegments, FindsOneSegmentPerPoseOnATable) {
  Scratch s;
  ASSERT_EQ(s.run({"simulate", "--seed", "6", "--poses", "faces", "-o", (s / "f.csv").string()})
                .exit_code,
            0);
  const ToolRun r = s.run({"segments", "--json", (s / "f.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["segments"].size(), 6u);
  EXPECT_EQ(j["orientations"].size(), 6u);
  for (const auto& seg : j["segments"]) {
    EXPECT_GT(seg["samples"].get<int>(), 100);  // most of each 3 s hold at 100 Hz
    EXPECT_GT(seg["first_line"].get<int>(), 3);
  }
  const ToolRun table = s.run({"segments", (s / "f.csv").string()});
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("6 segments"), std::string::npos) << table.out;
}

TEST(ToolApply, CorrectsWithTheTrueCalibrationToGravityWhileStill) {
  Scratch s;
  ASSERT_EQ(s.run({"simulate", "--seed", "12", "--noise-mg", "0", "--truth-out",
                   (s / "t.json").string(), "-o", (s / "in.csv").string()})
                .exit_code,
            0);
  const ToolRun r = s.run({"apply", "--calibration", (s / "t.json").string(),
                           (s / "in.csv").string(), "-o", (s / "out.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::SampleFile in = io::read_samples((s / "in.csv").string());
  const io::SampleFile out = io::read_samples((s / "out.csv").string());
  EXPECT_EQ(out.units, InputUnits::kMps2);
  ASSERT_EQ(out.samples.size(), in.samples.size());
  const Calibration truth = io::load_calibration(s / "t.json");
  for (std::size_t i = 0; i < in.samples.size(); i += 97) {
    EXPECT_EQ(out.samples[i].t_s, in.samples[i].t_s);
    EXPECT_NEAR((out.samples[i].v - truth.apply(in.samples[i].v)).norm(), 0.0, 1e-12);
  }
  // The first sample is mid-hold, where the corrected magnitude is gravity.
  EXPECT_NEAR(out.samples[0].v.norm(), truth.gravity_mps2, 1e-6);
}

TEST(ToolApply, RefusesSamplesInOtherUnitsThanTheCalibration) {
  Scratch s;
  ASSERT_EQ(s.run({"simulate", "--units", "counts", "--truth-out", (s / "t.json").string(), "-o",
                   (s / "c.csv").string()})
                .exit_code,
            0);
  ASSERT_EQ(s.run({"simulate", "--units", "g", "-o", (s / "g.csv").string()}).exit_code, 0);
  const ToolRun r = s.run({"apply", "-c", (s / "t.json").string(), (s / "g.csv").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("samples are in g"), std::string::npos) << r.err;
}

TEST(ToolApply, CalibrationWithANumberNoDoubleHoldsExitsTwoNamingTheLine) {
  Scratch s;
  ASSERT_EQ(
      s.run({"simulate", "--truth-out", (s / "t.json").string(), "-o", (s / "in.csv").string()})
          .exit_code,
      0);
  std::string text = slurp(s / "t.json");
  const auto at = text.find("\"bias\": [");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "1e400, ");
  spit(s / "t.json", text);
  const ToolRun r = s.run({"apply", "-c", (s / "t.json").string(), (s / "in.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((s / "t.json").string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("number overflow"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace accelcal::tool::testing
