#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "accelcal/error.hpp"
#include "protocol/binary_sample.hpp"
#include "protocol/codec.hpp"

namespace accelcal::protocol {
namespace {

Sample example_sample() {
  Sample s;
  s.seq = 4711;
  s.t_mono_ns = 12'345'678'901;
  s.time_unix_s = 1'796'000'000.25;
  s.acc_mps2 = {0.012345, -9.806650, 0.5};
  s.raw_g = Vector3{0.0012, -1.0001, 0.051};
  s.temp_c = 31.25;
  s.calibrated = true;
  return s;
}

TEST(Codec, SampleRoundTripsAtItsPrecision) {
  const Sample s = example_sample();
  const std::string line = encode(s);
  ASSERT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  const Sample back = std::get<Sample>(decode(line));
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.t_mono_ns, s.t_mono_ns);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(back.acc_mps2[axis], s.acc_mps2[axis], 1e-6);
    EXPECT_NEAR((*back.raw_g)[axis], (*s.raw_g)[axis], 1e-7);
  }
  EXPECT_NEAR(*back.temp_c, 31.25, 0.005);
  EXPECT_TRUE(back.calibrated);
}

TEST(Codec, SampleCarriesTheGyroAndWithRawItsReading) {
  Sample s = example_sample();
  s.gyro_rad_s = Vector3{0.0123456, -1.5, 3.25};
  s.gyro_raw_rad_s = Vector3{0.35, -0.0000001, 2.0};
  const Sample back = std::get<Sample>(decode(encode(s)));
  ASSERT_TRUE(back.gyro_rad_s && back.gyro_raw_rad_s);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR((*back.gyro_rad_s)[axis], (*s.gyro_rad_s)[axis], 1e-7);
    EXPECT_NEAR((*back.gyro_raw_rad_s)[axis], (*s.gyro_raw_rad_s)[axis], 1e-7);
  }
  std::string plain;
  append_sample(s, plain, /*with_raw=*/false);
  const Sample without_raw = std::get<Sample>(decode(plain));
  EXPECT_TRUE(without_raw.gyro_rad_s);
  EXPECT_FALSE(without_raw.gyro_raw_rad_s);
  EXPECT_EQ(plain.find("gyro_raw"), std::string::npos) << plain;
}

TEST(Codec, FieldsWithoutValueAreLeftOutNeverNull) {
  Sample s = example_sample();
  s.raw_g.reset();
  s.temp_c = std::nan("");
  const std::string line = encode(s);
  EXPECT_EQ(line.find("raw"), std::string::npos);
  EXPECT_EQ(line.find("temp_c"), std::string::npos);
  EXPECT_EQ(line.find("null"), std::string::npos);
  const std::string status = encode(Status{});
  EXPECT_EQ(status.find("null"), std::string::npos);
  EXPECT_EQ(status.find("predicted_error_mg"), std::string::npos);
}

// The daemon encodes each sample with and without "raw" from the one struct (issue 11: it
// copied the struct per sample to drop raw_g).
TEST(Codec, SampleWithoutRawLeavesTheRawReadingOut) {
  const Sample s = example_sample();
  std::string plain;
  append_sample(s, plain, /*with_raw=*/false);
  EXPECT_EQ(plain.find("raw"), std::string::npos) << plain;
  std::string with_raw;
  append_sample(s, with_raw);
  EXPECT_EQ(with_raw, encode(s));
  const Sample back = std::get<Sample>(decode(plain));
  EXPECT_FALSE(back.raw_g);
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_NEAR(back.acc_mps2[1], s.acc_mps2[1], 1e-6);
}

// WATCH tilt (1.2): roll and pitch only for the clients that asked, and only when known.
TEST(Codec, SampleCarriesTheTiltOnlyWhenAskedAndKnown) {
  Sample s = example_sample();
  s.roll_deg = 2.43219;
  s.pitch_deg = -1.79993;
  std::string with_tilt, without;
  append_sample(s, with_tilt, false, true);
  append_sample(s, without, false, false);
  EXPECT_NE(with_tilt.find(R"("roll_deg":2.4322,"pitch_deg":-1.7999)"), std::string::npos)
      << with_tilt;
  EXPECT_EQ(without.find("roll_deg"), std::string::npos) << without;
  const Sample back = std::get<Sample>(decode(with_tilt));
  EXPECT_NEAR(*back.roll_deg, 2.4322, 1e-9);
  EXPECT_NEAR(*back.pitch_deg, -1.7999, 1e-9);
  EXPECT_FALSE(std::get<Sample>(decode(without)).roll_deg);
  s.roll_deg.reset();  // moving: no tilt
  std::string moving;
  append_sample(s, moving, false, true);
  EXPECT_EQ(moving.find("roll_deg"), std::string::npos) << moving;
  const Level l{"stored", "level stored", 2.4, 1.8, 0.0};
  const auto lb = std::get<Level>(decode(encode(l)));
  EXPECT_EQ(lb.event, "stored");
  EXPECT_DOUBLE_EQ(*lb.pitch_deg, 1.8);
  EXPECT_EQ(std::string(class_name(lb)), "LEVEL");
  EXPECT_TRUE(std::get<Watch>(decode(encode(Watch{true, false, 0, 0, true}))).tilt);
  // A 1.1 daemon's WATCH has no tilt: false.
  EXPECT_FALSE(
      std::get<Watch>(decode(R"({"class":"WATCH","enable":true,"raw":false,"binary":false})"))
          .tilt);
  // Record versions (1.6): version 1 is written true, as a client before 1.6 reads it.
  const std::string v1 = encode(Watch{true, false, kBinaryRecordV1, kBinaryRecordV1, false});
  EXPECT_NE(v1.find(R"("binary":true)"), std::string::npos) << v1;
  EXPECT_NE(v1.find(R"("shm":true)"), std::string::npos) << v1;
  const std::string v2 = encode(Watch{true, false, kBinaryRecordV2, kBinaryRecordV2, false});
  EXPECT_NE(v2.find(R"("binary":2)"), std::string::npos) << v2;
  const Watch back2 = std::get<Watch>(decode(v2));
  EXPECT_EQ(back2.binary, kBinaryRecordV2);
  EXPECT_EQ(back2.shm, kBinaryRecordV2);
  EXPECT_EQ(std::get<Watch>(decode(v1)).binary, kBinaryRecordV1);
  EXPECT_THROW(decode(R"({"class":"WATCH","enable":true,"raw":false,"binary":3})"), Error);
}

// STATUS carries every driver and server counter by name (issue 11 item 7).
TEST(Codec, StatusCountersRoundTripByName) {
  Status s;
  s.driver = {{"samples", 12}, {"fifo_overflows", 3}, {"repeated_reads", 0}};
  s.server = {{"accept_failures", 7}};
  const std::string line = encode(s);
  EXPECT_NE(line.find(R"("driver":{)"), std::string::npos) << line;
  const Status back = std::get<Status>(decode(line));
  ASSERT_EQ(back.driver.size(), 3u);
  const auto value = [](const auto& counters, const std::string& name) {
    for (const auto& [n, v] : counters)
      if (n == name)
        return static_cast<std::int64_t>(v);
    return std::int64_t{-1};
  };
  EXPECT_EQ(value(back.driver, "fifo_overflows"), 3);
  EXPECT_EQ(value(back.driver, "samples"), 12);
  EXPECT_EQ(value(back.server, "accept_failures"), 7);
  EXPECT_THROW(decode(R"({"class":"STATUS","state":"streaming","sensor":"ok","sensor_kind":"sim",)"
                      R"("calibrated":false,"rate_hz":100,"samples":1,"sensor_errors":0,)"
                      R"("sensor_resets":1,"clients":1,"driver":{"polls":-1}})"),
               Error);
}

// HEALTH (protocol 1.2) on its own and inside STATUS; a temperature the sensor did not give is
// left out, never null.
TEST(Codec, HealthRoundTripsAloneAndInStatus) {
  Health h;
  h.verdict = "degraded";
  h.why = "residual +2.10 mg is 4.2 x its expected spread 0.50 mg at 31.0 C";
  h.residual_mg = 2.1;
  h.spread_mg = 0.5;
  h.temp_c = 31.0;
  h.predicted_error_mg = 0.87;
  h.samples = 1000;
  h.time_unix_s = 1766335800.5;
  const std::string line = encode(h);
  EXPECT_NE(line.find(R"("class":"HEALTH")"), std::string::npos) << line;
  const Health back = std::get<Health>(decode(line));
  EXPECT_EQ(back.verdict, "degraded");
  EXPECT_EQ(back.why, h.why);
  EXPECT_DOUBLE_EQ(back.residual_mg, 2.1);
  EXPECT_DOUBLE_EQ(*back.temp_c, 31.0);
  EXPECT_DOUBLE_EQ(*back.predicted_error_mg, 0.87);
  EXPECT_EQ(back.samples, 1000u);
  EXPECT_EQ(std::string(class_name(back)), "HEALTH");
  Status s;
  h.temp_c.reset();
  s.health = h;
  const std::string status_line = encode(s);
  EXPECT_EQ(status_line.find("temp_c"), std::string::npos) << status_line;
  EXPECT_EQ(status_line.find("null"), std::string::npos) << status_line;
  const Status sb = std::get<Status>(decode(status_line));
  ASSERT_TRUE(sb.health);
  EXPECT_EQ(sb.health->verdict, "degraded");
  EXPECT_FALSE(sb.health->temp_c);
  EXPECT_FALSE(std::get<Status>(decode(encode(Status{}))).health);
  EXPECT_THROW(decode(R"({"class":"HEALTH","verdict":"ok"})"), Error);  // 'why' missing
}

TEST(Codec, EveryClassRoundTrips) {
  CalProgress p;
  p.event = "solution";
  p.orientations = 5;
  p.predicted_error_mg = 2.5;
  p.next_orientation = Vector3{0.0, 0.6, 0.8};
  p.next_hint = "+Y+Z up";
  const auto pb = std::get<CalProgress>(decode(encode(p)));
  EXPECT_EQ(pb.event, "solution");
  EXPECT_EQ(pb.orientations, 5u);
  EXPECT_DOUBLE_EQ(*pb.predicted_error_mg, 2.5);
  EXPECT_DOUBLE_EQ((*pb.next_orientation)[2], 0.8);
  const CalResult r{true, "stored", nlohmann::json{{"model", "auto"}}};
  const auto rb = std::get<CalResult>(decode(encode(r)));
  EXPECT_TRUE(rb.accepted);
  EXPECT_EQ(rb.calibration["model"], "auto");
  EXPECT_EQ(std::string(class_name(decode(encode(Overflow{3, 9})))), "OVERFLOW");
  EXPECT_EQ(std::get<ErrorMessage>(decode(encode(ErrorMessage{"x\ny"}))).message, "x\ny");
  EXPECT_EQ(std::get<Version>(decode(encode(Version{"0.1.0"}))).proto_major, kProtocolMajor);
}

TEST(Codec, HistoryRoundTripsAndLeavesUnknownFiguresOut) {
  History h;
  HistoryItem good;
  good.number = 1;
  good.path = "/var/lib/accelcal/history/calibration-2.json";
  good.created_utc = "2026-12-21T10:00:00Z";
  good.predicted_error_mg = 0.72;
  good.residual_rms_mg = 0.31;
  good.orientations = 11;
  good.temp_c = 31.5;
  HistoryItem unbounded;
  unbounded.number = 2;
  unbounded.path = "b.json";
  unbounded.predicted_error_mg = std::numeric_limits<double>::infinity();
  HistoryItem broken;
  broken.number = 3;
  broken.path = "c.json";
  broken.error = "c.json: unsupported version 7";
  h.entries = {good, unbounded, broken};
  const std::string line = encode(h);
  EXPECT_EQ(line.find("null"), std::string::npos) << line;
  EXPECT_EQ(line.find("inf"), std::string::npos) << line;
  const auto back = std::get<History>(decode(line));
  ASSERT_EQ(back.entries.size(), 3u);
  EXPECT_EQ(back.entries[0].number, 1u);
  EXPECT_EQ(back.entries[0].path, good.path);
  EXPECT_EQ(*back.entries[0].created_utc, *good.created_utc);
  EXPECT_DOUBLE_EQ(*back.entries[0].predicted_error_mg, 0.72);
  EXPECT_DOUBLE_EQ(*back.entries[0].residual_rms_mg, 0.31);
  EXPECT_EQ(back.entries[0].orientations, 11u);
  EXPECT_DOUBLE_EQ(*back.entries[0].temp_c, 31.5);
  EXPECT_FALSE(back.entries[1].predicted_error_mg.has_value());
  EXPECT_EQ(*back.entries[2].error, *broken.error);
  EXPECT_EQ(std::string(class_name(back)), "HISTORY");
  EXPECT_THROW(decode(R"({"class":"HISTORY"})"), Error);
  EXPECT_THROW(decode(R"({"class":"HISTORY","entries":[{"number":-1,"path":"x"}]})"), Error);
}

TEST(Codec, DecodeNamesWhatIsWrong) {
  try {
    decode(R"({"class":"SAMPLE","seq":1})");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SAMPLE field 't_mono': missing"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(decode(R"({"class":"NOPE"})"), Error);
  EXPECT_THROW(decode("{not json"), Error);
}

float float_at(std::span<const std::byte> bytes, std::size_t offset) {
  float value = 0;
  std::memcpy(&value, bytes.data() + offset, sizeof value);
  return value;
}

TEST(BinarySample, RecordMatchesTheDocumentedLayout) {
  Sample s = example_sample();
  s.gyro_rad_s = Vector3{0.25, -0.5, 0.125};
  const Vector3 gyro_raw{0.3, -0.6, 0.15};
  const BinarySample record = to_binary(s, *s.raw_g, gyro_raw);
  std::array<std::byte, 80> bytes{};
  ASSERT_EQ(sizeof record, bytes.size());
  std::memcpy(bytes.data(), &record, sizeof record);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data()), 4), "ACS2");
  std::uint32_t flags = 0;
  std::memcpy(&flags, bytes.data() + 4, 4);
  EXPECT_EQ(flags, 0b111u);  // calibrated, temp_c, gyro
  std::uint64_t seq = 0;
  std::memcpy(&seq, bytes.data() + 8, 8);
  EXPECT_EQ(seq, s.seq);
  EXPECT_FLOAT_EQ(float_at(bytes, 24 + 8), 0.5f);
  EXPECT_FLOAT_EQ(float_at(bytes, 36 + 4), -1.0001f);
  EXPECT_FLOAT_EQ(float_at(bytes, 56 + 4), -0.5f);
  EXPECT_FLOAT_EQ(float_at(bytes, 68 + 8), 0.15f);
  const auto back = from_binary(bytes);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->t_mono_ns, s.t_mono_ns);
  EXPECT_TRUE(back->calibrated);
  EXPECT_FLOAT_EQ(static_cast<float>(*back->temp_c), 31.25f);
  ASSERT_TRUE(back->gyro_rad_s && back->gyro_raw_rad_s);
  EXPECT_FLOAT_EQ(static_cast<float>((*back->gyro_rad_s)[2]), 0.125f);
  EXPECT_FLOAT_EQ(static_cast<float>((*back->gyro_raw_rad_s)[0]), 0.3f);
  EXPECT_FALSE(from_binary(std::span(bytes).first(79)));  // cut short
  bytes[0] = std::byte{'{'};
  EXPECT_FALSE(from_binary(bytes));
}

// ACS1, for clients before protocol 1.6: the first 56 bytes of ACS2, magic "ACS1", no gyro.
TEST(BinarySample, VersionOneIsTheFrontOfVersionTwo) {
  Sample s = example_sample();
  s.gyro_rad_s = Vector3{0.25, -0.5, 0.125};
  const BinarySample record = to_binary(s, *s.raw_g, {0.3, -0.6, 0.15});
  const auto v1 = to_binary_v1(record);
  ASSERT_EQ(v1.size(), 56u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(v1.data()), 4), "ACS1");
  std::uint32_t flags = 0;
  std::memcpy(&flags, v1.data() + 4, 4);
  EXPECT_EQ(flags, 0b011u);
  EXPECT_EQ(std::memcmp(v1.data() + 8, reinterpret_cast<const std::byte*>(&record) + 8, 48), 0);
  EXPECT_EQ(
      binary_record_size(std::span<const char, 4>(reinterpret_cast<const char*>(v1.data()), 4)),
      56u);
  const auto back = from_binary(v1);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->seq, s.seq);
  EXPECT_FLOAT_EQ(static_cast<float>(back->acc_mps2[2]), 0.5f);
  EXPECT_FALSE(back->gyro_rad_s);
  EXPECT_FALSE(back->gyro_raw_rad_s);
  // Without a gyro reading, ACS2 says so too.
  s.gyro_rad_s.reset();
  const BinarySample no_gyro = to_binary(s, *s.raw_g, {});
  EXPECT_EQ(no_gyro.flags & kBinaryFlagHasGyro, 0u);
  EXPECT_FALSE(from_binary(std::as_bytes(std::span(&no_gyro, 1)))->gyro_rad_s);
}

TEST(Codec, UnboundedPredictedErrorIsLeftOutNeverNull) {
  // A calibration without quality.predicted_rms_error_mg is "unbounded" (+inf): STATUS carried
  // "predicted_error_mg":null, against the protocol's rule.
  Status st;
  st.predicted_error_mg = std::numeric_limits<double>::infinity();
  const std::string line = encode(st);
  EXPECT_EQ(line.find("null"), std::string::npos) << line;
  EXPECT_EQ(line.find("predicted_error_mg"), std::string::npos) << line;
  CalProgress p;
  p.predicted_error_mg = std::nan("");
  p.gravity = Vector3{0.0, std::numeric_limits<double>::infinity(), 1.0};
  const std::string progress = encode(p);
  EXPECT_EQ(progress.find("null"), std::string::npos) << progress;
  EXPECT_EQ(progress.find("gravity"), std::string::npos) << progress;
}

TEST(Codec, NullOptionalFromAnOlderDaemonDecodesAsAbsent) {
  // What daemons up to 0.1.0 sent; accelctl watch failed on it ("wrong type (null)").
  const auto m = decode(
      R"({"class":"STATUS","state":"idle","sensor":"ok","sensor_kind":"sim","calibrated":true,)"
      R"("rate_hz":100,"samples":1,"sensor_errors":0,"sensor_resets":0,"clients":1,)"
      R"("predicted_error_mg":null})");
  ASSERT_TRUE(std::holds_alternative<Status>(m));
  EXPECT_FALSE(std::get<Status>(m).predicted_error_mg.has_value());
  EXPECT_THROW(decode(R"({"class":"STATUS","state":null})"), Error);  // required: still refused
}

TEST(Codec, DecodeOfANumberNoDoubleHoldsIsTheProjectsError) {
  const std::string line =
      R"({"class":"STATUS","state":"idle","sensor":"ok","sensor_kind":"sim","calibrated":true,)"
      R"("rate_hz":1e400,"samples":1,"sensor_errors":0,"sensor_resets":0,"clients":1})";
  try {
    decode(line);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
    // 1e400 takes columns 96 to 100: the error points at its last character.
    EXPECT_NE(std::string(e.what()).find("column 100"), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    FAIL() << "escaped as a foreign exception: " << e.what();
  }
}

TEST(Codec, DecodeChecksIntegersInTheirOwnType) {
  // clients is an int: 4294967297 must not become 1.
  const std::string status =
      R"({"class":"STATUS","state":"idle","sensor":"ok","sensor_kind":"sim","calibrated":true,)"
      R"("rate_hz":100,"samples":1,"sensor_errors":0,"sensor_resets":0,"clients":)";
  EXPECT_EQ(std::get<Status>(decode(status + "2}")).clients, 2);
  for (const char* bad : {"4294967297}", "-4294967297}", "1.5}", "true}"}) {
    try {
      decode(status + bad);
      ADD_FAILURE() << "accepted clients " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("STATUS field 'clients'"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(
      decode(R"({"class":"SAMPLE_RING","capacity":4294967296,"record_size":64,"bytes":1})"), Error);
  EXPECT_THROW(decode(R"({"class":"OVERFLOW","dropped":-1,"total_dropped":1})"), Error);
  // A time whose nanoseconds do not fit in 64 bits.
  EXPECT_THROW(decode(R"({"class":"SAMPLE","seq":1,"t_mono":1e300,"time":0,"acc":[0,0,0],)"
                      R"("calibrated":false})"),
               Error);
}

}  // namespace
}  // namespace accelcal::protocol
