#include <gtest/gtest.h>

#include <sstream>

#include "io/sample_reader.hpp"
#include "io/sample_writer.hpp"

namespace accelcal::io {
namespace {

TEST(SampleWriter, GyroColumnsReadBackToTheSameDoubles) {
  std::ostringstream out;
  SampleWriterOptions options;
  options.with_temperature = true;
  options.with_gyro = true;
  SampleWriter writer(out, options);
  Sample s;
  s.t_s = 0.5;
  s.v = Eigen::Vector3d(0.1, 0.2, 1.0 / 3.0);
  s.temp_c = 26.25;
  const Eigen::Vector3d rate(-0.01, 1.0 / 7.0, 3.5);
  writer.write(s, rate);
  const SampleFile back = parse_samples(out.str(), "round-trip");
  ASSERT_EQ(back.gyro.size(), 1u);
  EXPECT_EQ(back.gyro[0], rate);
  EXPECT_EQ(back.samples[0].v, s.v);
  EXPECT_EQ(back.samples[0].temp_c, 26.25);
  EXPECT_EQ(back.column_names.size(), 8u);
}

TEST(SampleWriter, WhatItWritesReadsBackToTheSameDoubles) {
  std::vector<Sample> in;
  for (int i = 0; i < 50; ++i) {
    Sample s;
    s.t_s = 0.01 * i + 1e-9 / 3.0;
    s.v = Eigen::Vector3d(1.0 / (i + 3), -2.0 / 7.0 * i, 32768.0 + i * 0.1);
    s.temp_c = 25.0 + i / 11.0;
    in.push_back(s);
  }
  for (bool with_temp : {false, true}) {
    std::ostringstream out;
    SampleWriter writer(
        out, {.with_temperature = with_temp, .units = InputUnits::kRaw, .comment = "test stream"});
    for (const Sample& s : in)
      writer.write(s);
    EXPECT_EQ(writer.written(), in.size());
    const SampleFile back = parse_samples(out.str(), "round-trip");
    ASSERT_EQ(back.samples.size(), in.size());
    EXPECT_EQ(back.units, InputUnits::kRaw);
    EXPECT_EQ(back.has_temperature, with_temp);
    for (std::size_t i = 0; i < in.size(); ++i) {
      EXPECT_EQ(back.samples[i].t_s, in[i].t_s);
      EXPECT_EQ(back.samples[i].v, in[i].v);
      if (with_temp) {
        EXPECT_EQ(back.samples[i].temp_c, in[i].temp_c);
      }
    }
  }
}

TEST(SampleWriter, AMissingTemperatureRepeatsTheLastOneSoTheFileStaysReadable) {
  std::ostringstream out;
  SampleWriterOptions options;
  options.with_temperature = true;
  SampleWriter writer(out, options);
  Sample a;
  a.temp_c = 30.5;
  writer.write(a);
  Sample b;
  b.t_s = 0.01;  // temp_c NaN
  writer.write(b);
  const SampleFile back = parse_samples(out.str(), "w");
  ASSERT_EQ(back.samples.size(), 2u);
  EXPECT_EQ(back.samples[1].temp_c, 30.5);
  EXPECT_FALSE(back.units.has_value());
}

TEST(SampleWriter, FormatsOneLineWithoutNewline) {
  Sample s;
  s.t_s = 0.5;
  s.v = Eigen::Vector3d(1, -0.25, 3e-5);
  EXPECT_EQ(format_sample_line(s, false), "0.5,1,-0.25,3e-05");
}

}  // namespace
}  // namespace accelcal::io
