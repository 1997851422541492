#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "io/format_error.hpp"
#include "io/sample_reader.hpp"

namespace accelcal::io {
namespace {

// Parses `text` expecting a FormatError; returns it for the caller to check.
FormatError parse_error(const std::string& text) {
  try {
    parse_samples(text, "in.csv");
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return FormatError("", 0, 0, "");
}

TEST(SampleReader, ReadsCommaSemicolonAndWhitespaceSeparatedColumns) {
  for (const char* text : {"0,1,2,3\n0.01,4,5,6\n", "0;1;2;3\n0.01;4;5;6\n",
                           "0 1\t2   3\n  0.01 4 5 6  \n", "0 , 1 ,2, 3\r\n0.01,4,5,6\r\n"}) {
    const SampleFile f = parse_samples(text, "in.csv");
    ASSERT_EQ(f.samples.size(), 2u) << text;
    EXPECT_DOUBLE_EQ(f.samples[1].t_s, 0.01);
    EXPECT_EQ(f.samples[1].v, Eigen::Vector3d(4, 5, 6));
    EXPECT_FALSE(f.has_temperature);
    EXPECT_TRUE(std::isnan(f.samples[0].temp_c));
  }
}

TEST(SampleReader, ReadsHeaderCommentsTemperatureAndUnits) {
  const SampleFile f = parse_samples(
      "# recorded by hand\n# units: counts\n\nt_s,ax,ay,az,temp_c\n"
      "1.5,+100,-200,16384,24.5  # trailing comment\n1.6,1e2,2.5E-1,-3,25\n",
      "in.csv");
  ASSERT_EQ(f.samples.size(), 2u);
  EXPECT_TRUE(f.has_temperature);
  EXPECT_EQ(f.units, InputUnits::kCounts);
  EXPECT_EQ(f.column_names, (std::vector<std::string>{"t_s", "ax", "ay", "az", "temp_c"}));
  EXPECT_EQ(f.samples[0].v, Eigen::Vector3d(100, -200, 16384));
  EXPECT_DOUBLE_EQ(f.samples[0].temp_c, 24.5);
  EXPECT_DOUBLE_EQ(f.samples[1].v.y(), 0.25);
}

TEST(SampleReader, ReadsGyroColumnsWithAndWithoutTemperature) {
  const SampleFile seven = parse_samples("0,1,2,3,0.1,-0.2,0.3\n0.01,4,5,6,7,8,9\n", "in.csv");
  ASSERT_EQ(seven.gyro.size(), 2u);
  EXPECT_FALSE(seven.has_temperature);
  EXPECT_EQ(seven.samples[1].v, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(seven.gyro[0], Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_TRUE(std::isnan(seven.samples[0].temp_c));

  const SampleFile eight =
      parse_samples("t_s,ax,ay,az,gx,gy,gz,temp_c\n0 1 2 3 32768 32700 32800 24.5\n", "in.csv");
  ASSERT_EQ(eight.gyro.size(), 1u);
  EXPECT_TRUE(eight.has_temperature);
  EXPECT_EQ(eight.gyro[0], Eigen::Vector3d(32768, 32700, 32800));
  EXPECT_DOUBLE_EQ(eight.samples[0].temp_c, 24.5);

  EXPECT_TRUE(parse_samples("0,1,2,3,4\n", "in.csv").gyro.empty());
}

TEST(SampleReader, SixColumnsIsNoLayout) {
  const FormatError e = parse_error("0 1 2 3 4 5\n");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_NE(std::string(e.what()).find("6 columns"), std::string::npos) << e.what();
  const FormatError h = parse_error("t,ax,ay,az,gx,gy\n0 1 2 3 4 5\n");
  EXPECT_NE(std::string(h.what()).find("header line has 6 columns"), std::string::npos) << h.what();
  const FormatError g = parse_error("0,1,2,3,4,5,6\n0,1,2,3,4,5,6,7\n");  // then 8 columns
  EXPECT_EQ(g.line(), 2u);
  EXPECT_NE(std::string(g.what()).find("too many columns"), std::string::npos) << g.what();
}

TEST(SampleReader, EmptyInputIsAnError) {
  for (const char* text : {"", "# only a comment\n\n", "t,ax,ay,az\n"}) {
    const FormatError e = parse_error(text);
    EXPECT_NE(std::string(e.what()).find("no samples"), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "in.csv");
  }
}

TEST(SampleReader, NonFiniteNumbersNameLineAndColumn) {
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    const FormatError e = parse_error(std::string("0,1,2,3\n0.1,1,") + bad + ",3\n");
    EXPECT_EQ(e.line(), 2u) << bad;
    EXPECT_EQ(e.column(), 7u) << bad;
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("in.csv:2:7: ", 0), 0u) << e.what();
  }
}

TEST(SampleReader, TemperatureOutOfRangeNamesLineAndColumn) {
  const FormatError e = parse_error("0,0,0,1,25\n0.1,0,0,1,298.15\n");  // Kelvin
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 11u);
  EXPECT_NE(std::string(e.what()).find("temperature (column 5) out of range: '298.15'"),
            std::string::npos)
      << e.what();
  EXPECT_EQ(parse_samples("0,0,0,1,-40\n0.1,0,0,1,85\n", "in.csv").samples[1].temp_c, 85.0);
}

TEST(SampleReader, TimeGoingBackwardsNamesTheLine) {
  const FormatError e = parse_error("0 1 2 3\n# c\n0.2 1 2 3\n0.1 1 2 3\n");
  EXPECT_EQ(e.line(), 4u);
  EXPECT_EQ(e.column(), 1u);
  EXPECT_NE(std::string(e.what()).find("backwards"), std::string::npos) << e.what();
}

TEST(SampleReader, WrongColumnCountNamesLineAndColumn) {
  {
    const FormatError e = parse_error("0,1,2,3\n0.1,1,2\n");  // too few: points at the end
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 8u);
    EXPECT_NE(std::string(e.what()).find("too few columns"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0,1,2,3\n0.1,1,2,3,4\n");  // more than line 1
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 11u);
    EXPECT_NE(std::string(e.what()).find("too many columns"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0 1 2\n");  // never enough
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("too few"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0 1 2 3 4 5 6 7 8\n");  // beyond the widest layout
    EXPECT_EQ(e.column(), 17u);
    EXPECT_NE(std::string(e.what()).find("too many columns"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("t,x,y\n0,1,2,3\n");  // a header of 3 names
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("header"), std::string::npos) << e.what();
  }
}

TEST(SampleReader, NonNumericFieldsAreQuotedWithTheirPlace) {
  {
    const FormatError e = parse_error("0,1,2,3\n0.1,1,abc,3\n");
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 7u);
    EXPECT_NE(std::string(e.what()).find("'abc'"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0,1,2,3\n0.1,1,2.5x,3\n");  // number with junk after it
    EXPECT_EQ(e.column(), 7u);
    EXPECT_NE(std::string(e.what()).find("'2.5x'"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0,1,2,3\nt,ax,ay,az\n");  // a header after data
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 1u);
  }
  {
    const FormatError e = parse_error("0,1,,3\n");
    EXPECT_EQ(e.column(), 5u);
    EXPECT_NE(std::string(e.what()).find("empty field"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0,1,2,3,\n");
    EXPECT_NE(std::string(e.what()).find("empty field"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("# units: furlongs\n0,1,2,3\n");
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("furlongs"), std::string::npos) << e.what();
  }
  {
    const FormatError e = parse_error("0,1,2,1e999\n");
    EXPECT_EQ(e.column(), 7u);
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

TEST(SampleReader, MissingFileIsASystemErrorNamingIt) {
  try {
    read_samples("/nonexistent/samples.csv");
    FAIL() << "no error";
  } catch (const FormatError&) {
    FAIL() << "a missing file is not malformed input";
  } catch (const SystemError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/samples.csv"), std::string::npos);
  }
}

TEST(SampleReader, ReadsTheXsensRecordingAsItIs) {
  const std::filesystem::path path =
      std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_acc.mat";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " absent";
  const SampleFile f = read_samples(path.string());
  ASSERT_EQ(f.samples.size(), 51175u);
  EXPECT_NEAR(f.samples.front().t_s, 0.0298, 1e-4);
  EXPECT_NEAR(f.samples.back().t_s, 511.7, 0.1);
  for (const Sample& s : f.samples) {
    for (int axis = 0; axis < 3; ++axis) {
      ASSERT_GE(s.v[axis], 26922.0);
      ASSERT_LE(s.v[axis], 40115.0);
    }
  }
}

}  // namespace
}  // namespace accelcal::io
