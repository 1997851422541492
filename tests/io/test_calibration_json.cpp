#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
#include "sample_calibration.hpp"

namespace accelcal::io {
namespace {

using nlohmann::json;

void expect_same(const Calibration& a, const Calibration& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.input_units, b.input_units);
  EXPECT_EQ(a.gravity_mps2, b.gravity_mps2);
  EXPECT_EQ(a.matrix, b.matrix);
  EXPECT_EQ(a.bias, b.bias);
  EXPECT_EQ(a.parameter_names, b.parameter_names);
  EXPECT_EQ(a.parameter_std, b.parameter_std);
  EXPECT_EQ(a.covariance, b.covariance);
  EXPECT_EQ(a.prior_dominated, b.prior_dominated);
  EXPECT_EQ(a.quality.converged, b.quality.converged);
  EXPECT_EQ(a.quality.iterations, b.quality.iterations);
  EXPECT_EQ(a.quality.residual_rms_mg, b.quality.residual_rms_mg);
  EXPECT_EQ(a.quality.residual_max_mg, b.quality.residual_max_mg);
  EXPECT_EQ(a.quality.predicted_rms_error_mg, b.quality.predicted_rms_error_mg);
  EXPECT_EQ(a.quality.condition_number, b.quality.condition_number);
  EXPECT_EQ(a.quality.orientations, b.quality.orientations);
  ASSERT_EQ(a.orientations.size(), b.orientations.size());
  for (std::size_t i = 0; i < a.orientations.size(); ++i) {
    const auto& x = a.orientations[i];
    const auto& y = b.orientations[i];
    EXPECT_EQ(x.mean, y.mean);
    EXPECT_EQ(x.variance, y.variance);
    EXPECT_EQ(x.samples, y.samples);
    EXPECT_EQ(x.segments, y.segments);
    EXPECT_EQ(std::isnan(x.temp_c), std::isnan(y.temp_c));
    if (!std::isnan(x.temp_c)) {
      EXPECT_EQ(x.temp_c, y.temp_c);
    }
    EXPECT_EQ(x.residual_mg, y.residual_mg);
    EXPECT_EQ(x.rejected, y.rejected);
    EXPECT_EQ(x.reject_reason, y.reject_reason);
  }
  EXPECT_EQ(a.created_utc, b.created_utc);
  EXPECT_EQ(a.sensor.kind, b.sensor.kind);
  EXPECT_EQ(a.sensor.bus, b.sensor.bus);
  EXPECT_EQ(a.sensor.address, b.sensor.address);
  EXPECT_EQ(a.sensor.who_am_i, b.sensor.who_am_i);
  EXPECT_EQ(a.sensor.range_g, b.sensor.range_g);
  EXPECT_EQ(a.sensor.source, b.sensor.source);
}

// The text of a valid file with one field replaced (or removed for a null `value`).
std::string with_field(const json::json_pointer& where, const json* value) {
  json j = json::parse(calibration_to_text(testing::full_calibration()));
  if (value == nullptr)
    j.at(where.parent_pointer()).erase(where.back());
  else
    j[where] = *value;
  return j.dump(2);
}

std::string load_error(const std::string& text) {
  try {
    parse_calibration(text, "cal.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

TEST(CalibrationJson, RoundTripKeepsEveryField) {
  const Calibration c = testing::full_calibration();
  const std::string text = calibration_to_text(c);
  expect_same(c, parse_calibration(text, "cal.json"));
  // Also through nlohmann's ADL hooks, as a protocol message embeds it.
  const json j = c;
  expect_same(c, j.get<Calibration>());
}

TEST(CalibrationJson, FieldsWithoutValueAreLeftOutNotNull) {
  Calibration c = testing::full_calibration();
  c.quality.predicted_rms_error_mg = std::numeric_limits<double>::infinity();
  c.sensor.bus.clear();
  const json j = json::parse(calibration_to_text(c));
  EXPECT_FALSE(j["quality"].contains("predicted_rms_error_mg"));
  EXPECT_FALSE(j["orientations"][1].contains("temp_c"));
  EXPECT_FALSE(j["sensor"].contains("bus"));
  EXPECT_EQ(j.dump().find("null"), std::string::npos);
  EXPECT_TRUE(std::isinf(parse_calibration(j.dump(), "c").quality.predicted_rms_error_mg));
}

TEST(CalibrationJson, RefusesToWriteANonFiniteMatrix) {
  Calibration c = testing::full_calibration();
  c.matrix(1, 2) = std::nan("");
  EXPECT_THROW(calibration_to_text(c), Error);
}

TEST(CalibrationJson, NullInTheMatrixNamesTheElement) {
  const json null_value = nullptr;
  EXPECT_EQ(load_error(with_field(json::json_pointer("/matrix/1/2"), &null_value)),
            "cal.json: field 'matrix'[1][2]: expected a finite number, got null");
}

TEST(CalibrationJson, NaNLiteralIsASyntaxErrorWithLineAndColumn) {
  std::string text = calibration_to_text(testing::full_calibration());
  const auto at = text.find("-8.1e-06");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 8, "NaN");
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) {
    col = text[i] == '\n' ? 1 : col + 1;
    line += text[i] == '\n';
  }
  const std::string msg = load_error(text);
  EXPECT_EQ(msg.rfind("cal.json:" + std::to_string(line) + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid JSON"), std::string::npos) << msg;
}

TEST(CalibrationJson, TruncatedFileGivesLineAndColumn) {
  const std::string text = calibration_to_text(testing::full_calibration());
  const std::string msg = load_error(text.substr(0, text.size() / 2));
  EXPECT_EQ(msg.rfind("cal.json:", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid JSON"), std::string::npos) << msg;
  EXPECT_NE(load_error("").find("empty file"), std::string::npos);
}

TEST(CalibrationJson, WrongVersionAndFormatAreRefused) {
  const json v4 = 4;
  EXPECT_NE(
      load_error(with_field(json::json_pointer("/version"), &v4))
          .find("field 'version': unsupported version 4 (this accelcal reads versions 1 to 3)"),
      std::string::npos);
  const json other = "something-else";
  EXPECT_NE(load_error(with_field(json::json_pointer("/format"), &other)).find("field 'format'"),
            std::string::npos);
  EXPECT_NE(load_error("[1,2]").find("expected a JSON object"), std::string::npos);
}

TEST(CalibrationJson, MissingRequiredFieldsAreNamed) {
  for (const char* field :
       {"format", "version", "model", "input_units", "gravity_mps2", "matrix", "bias"}) {
    const std::string msg =
        load_error(with_field(json::json_pointer(std::string("/") + field), nullptr));
    EXPECT_NE(msg.find(std::string("field '") + field + "': missing"), std::string::npos) << msg;
  }
  const std::string msg =
      load_error(with_field(json::json_pointer("/orientations/0/mean"), nullptr));
  EXPECT_NE(msg.find("field 'orientations'[0].'mean': missing"), std::string::npos) << msg;
}

TEST(CalibrationJson, WrongShapesAreNamed) {
  struct Case {
    const char* pointer;
    json value;
    const char* expected;
  };
  const Case cases[] = {
      {"/matrix", json::array({json::array({1, 0, 0}), json::array({0, 1, 0})}),
       "field 'matrix': expected an array of 3, got an array of 2"},
      {"/matrix/2", json::array({0, 1}), "field 'matrix'[2]: expected an array of 3"},
      {"/bias", json::array({1, 2, 3, 4}), "field 'bias': expected an array of 3"},
      {"/bias/0", "12", "field 'bias'[0]: expected a finite number, got the string \"12\""},
      {"/parameters/std", json::array({1, 2}), "field 'parameters'.'std': expected an array of 9"},
      {"/parameters/covariance/3", json::array({1}), "field 'parameters'.'covariance'[3]"},
      {"/parameters/prior_dominated/0", "k9", "\"k9\" is not one of"},
      {"/orientations/1/samples", 0, "field 'orientations'[1].'samples': expected an integer in"},
      {"/orientations/0/variance/2", -1.0, "'variance'[2]: cannot be negative"},
      {"/orientations/1/reject_reason", "", "must say why"},
      {"/model", "affine", "field 'model': unknown model \"affine\""},
      {"/input_units", "volts", "field 'input_units': unknown units"},
      {"/gravity_mps2", 1.0, "field 'gravity_mps2': expected local gravity"},
      {"/matrix",
       json::array({json::array({1, 2, 3}), json::array({2, 4, 6}), json::array({0, 0, 1})}),
       "field 'matrix': the matrix is singular"},
      {"/quality/converged", "yes", "field 'quality'.'converged': expected true or false"},
      {"/quality/residual_rms_mg", -1, "cannot be negative"},
      {"/sensor/address", 300, "field 'sensor'.'address': expected an integer in [0, 127]"},
      {"/sensor", json::object(), "field 'sensor'.'kind': missing"},
      {"/created_utc", "yesterday", "field 'created_utc': expected a UTC time"},
      {"/orientations", json::object(), "field 'orientations': expected an array"},
  };
  for (const Case& c : cases) {
    const std::string msg = load_error(with_field(json::json_pointer(c.pointer), &c.value));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.pointer << " -> " << msg;
    EXPECT_EQ(msg.rfind("cal.json: field '", 0), 0u) << msg;
  }
}

TEST(CalibrationJson, OnlyTheCoreFieldsAreRequired) {
  const std::string text = R"({"format": "accelcal-calibration", "version": 1, "model": "full",
    "input_units": "g", "gravity_mps2": 9.80665,
    "matrix": [[9.8, 0, 0], [0, 9.8, 0], [0, 0, 9.8]], "bias": [0.01, 0, -0.02]})";
  const Calibration c = parse_calibration(text, "min.json");
  EXPECT_EQ(c.model, Model::kFull);
  EXPECT_DOUBLE_EQ(c.bias.z(), -0.02);
  EXPECT_TRUE(c.orientations.empty());
}

TEST(CalibrationJson, NumberNoDoubleHoldsIsAFormatErrorWithLineAndColumn) {
  std::string text = calibration_to_text(testing::full_calibration());
  const auto at = text.find("-8.1e-06");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 8, "1e400");
  std::size_t line = 1;
  for (std::size_t i = 0; i < at; ++i)
    line += text[i] == '\n';
  std::string msg;
  try {
    parse_calibration(text, "cal.json");
  } catch (const FormatError& e) {
    msg = e.what();
    EXPECT_EQ(e.line(), line);
  } catch (const std::exception& e) {
    FAIL() << "escaped as a foreign exception: " << e.what();
  }
  EXPECT_EQ(msg.rfind("cal.json:" + std::to_string(line) + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("number overflow"), std::string::npos) << msg;
}

}  // namespace
}  // namespace accelcal::io

namespace accelcal::io {
namespace {

Calibration with_temperature() {
  Calibration c = testing::full_calibration();
  TemperatureModel t;
  t.reference_c = 30.0;
  t.bias_per_c = Eigen::Vector3d(8.2, -7.5, 14.0);  // raw counts per C
  t.scale_per_c = Eigen::Vector3d(1.5e-4, -2e-5, 9e-5);
  t.min_seen_c = 20.0;
  t.max_seen_c = 40.0;
  t.predicted_mse_mg2 = {0.09, 0.001, 0.0004};
  c.temperature = t;
  return c;
}

std::string temperature_text_with(const char* pointer, const json* value) {
  json j = json::parse(calibration_to_text(with_temperature()));
  if (value == nullptr)
    j[json::json_pointer(pointer).parent_pointer()].erase(json::json_pointer(pointer).back());
  else
    j[json::json_pointer(pointer)] = *value;
  return j.dump();
}

TEST(CalibrationJsonTemperature, RoundTripsAsVersion2) {
  const Calibration c = with_temperature();
  const std::string text = calibration_to_text(c);
  EXPECT_EQ(json::parse(text)["version"], 2);
  const Calibration back = parse_calibration(text, "cal.json");
  ASSERT_TRUE(back.temperature.has_value());
  EXPECT_EQ(back.temperature->reference_c, 30.0);
  EXPECT_EQ(back.temperature->bias_per_c, c.temperature->bias_per_c);
  EXPECT_EQ(back.temperature->scale_per_c, c.temperature->scale_per_c);
  EXPECT_EQ(back.temperature->min_seen_c, 20.0);
  EXPECT_EQ(back.temperature->max_seen_c, 40.0);
  EXPECT_EQ(back.temperature->predicted_mse_mg2, c.temperature->predicted_mse_mg2);
  // The predicted error at T is the quadratic: at 50 C (dT = 20) 0.09 + 0.02 + 0.16.
  EXPECT_NEAR(back.predicted_rms_error_mg(50.0), std::sqrt(0.27), 1e-12);
  EXPECT_EQ(back.predicted_rms_error_mg(std::nan("")), c.quality.predicted_rms_error_mg);
}

TEST(CalibrationJsonTemperature, FilesWithoutTemperatureStayVersion1) {
  const std::string text = calibration_to_text(testing::full_calibration());
  EXPECT_EQ(json::parse(text)["version"], 1);
  EXPECT_FALSE(parse_calibration(text, "cal.json").temperature.has_value());
}

TEST(CalibrationJsonTemperature, TermsTheReaderCannotMatchAreRefused) {
  // A version 1 file with temperature terms, a version 2 file without: both refused, never
  // read as a temperature-blind correction.
  const json v1 = 1;
  EXPECT_NE(load_error(temperature_text_with("/version", &v1)).find("field 'temperature'"),
            std::string::npos);
  EXPECT_NE(load_error(temperature_text_with("/temperature", nullptr))
                .find("field 'temperature': missing (required in version 2)"),
            std::string::npos);
}

TEST(CalibrationJsonTemperature, BadTemperatureFieldsAreNamed) {
  const json null_value = nullptr;
  const json hot = 120.0;
  const json steep = json::array({0.02, 0.0, 0.0});
  const json backwards = json::array({40.0, 20.0});
  const json negative = json::array({-1.0, 0.0, 0.1});
  struct Case {
    const char* pointer;
    const json* value;
    const char* expected;
  };
  for (const Case& c : {
           Case{"/temperature/reference_c", nullptr, "field 'temperature'.'reference_c': missing"},
           Case{"/temperature/reference_c", &null_value,
                "field 'temperature'.'reference_c': expected a finite number, got null"},
           Case{"/temperature/reference_c", &hot,
                "'temperature'.'reference_c': expected a "
                "temperature in [-40, 85] C"},
           Case{"/temperature/bias_per_c", nullptr, "field 'temperature'.'bias_per_c': missing"},
           Case{"/temperature/scale_per_c/1", &null_value, "'temperature'.'scale_per_c'[1]"},
           Case{"/temperature/scale_per_c", &steep, "'temperature'.'scale_per_c'[0]: a scale"},
           Case{"/temperature/seen_c", &backwards, "'temperature'.'seen_c': expected [lowest"},
           Case{"/temperature/predicted_mse_mg2", &negative, "'temperature'.'predicted_mse_mg2'"},
           Case{"/orientations/0/temp_c", &hot,
                "'orientations'[0].'temp_c': expected a "
                "temperature"},
           Case{"/orientations/0/temp_c", &null_value,
                "'orientations'[0].'temp_c': expected a finite number, got null"},
       }) {
    const std::string msg = load_error(temperature_text_with(c.pointer, c.value));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.pointer << ": " << msg;
  }
}

TEST(CalibrationTemperature, ApplyUsesTheReadingsTemperature) {
  Calibration c = Calibration::nominal(InputUnits::kG);
  c.bias = Eigen::Vector3d(0.01, 0.0, 0.0);
  TemperatureModel t;
  t.reference_c = 25.0;
  t.bias_per_c = Eigen::Vector3d(0.001, 0.0, 0.0);
  t.scale_per_c = Eigen::Vector3d(0.0, 0.0, 0.001);
  c.temperature = t;
  const Eigen::Vector3d p(0.011, 0.0, 1.0);
  // At 35 C: bias 0.02, z scale 1.01.
  const Eigen::Vector3d a = c.apply(p, 35.0);
  EXPECT_NEAR(a.x(), 9.80665 * (0.011 - 0.02), 1e-12);
  EXPECT_NEAR(a.z(), 9.80665 * 1.01, 1e-12);
  EXPECT_EQ(c.apply(p, std::nan("")), c.apply(p));
  EXPECT_EQ(c.apply(p, 25.0), c.apply(p));
}

}  // namespace
}  // namespace accelcal::io

namespace accelcal::io {
namespace {

Calibration with_alignment() {
  Calibration c = testing::full_calibration();
  CarrierAlignment a;
  a.rotation = level_rotation(Eigen::Vector3d(-0.0314, 0.0419, 0.9986));  // about 3 deg
  a.created_utc = "2026-12-21T16:30:00Z";
  c.alignment = a;
  return c;
}

std::string alignment_text_with(const Calibration& c, const char* pointer, const json* value) {
  json j = json::parse(calibration_to_text(c));
  if (value == nullptr)
    j[json::json_pointer(pointer).parent_pointer()].erase(json::json_pointer(pointer).back());
  else
    j[json::json_pointer(pointer)] = *value;
  return j.dump(2);
}

TEST(CalibrationJsonAlignment, RoundTripsAsVersion3WithTheAnglesForPeople) {
  Calibration c = with_alignment();
  c.alignment->heading_from = RaisedAxis::kMinusY;
  const std::string text = calibration_to_text(c);
  const json j = json::parse(text);
  EXPECT_EQ(j["version"], 3);
  const MountAngles m = mount_angles(c.alignment->rotation);
  EXPECT_EQ(j["alignment"]["roll_deg"], m.roll_deg);
  EXPECT_EQ(j["alignment"]["heading_from"], "-y");
  const Calibration back = parse_calibration(text, "cal.json");
  ASSERT_TRUE(back.alignment);
  EXPECT_EQ(back.alignment->rotation, c.alignment->rotation);
  EXPECT_EQ(back.alignment->heading_from, RaisedAxis::kMinusY);
  EXPECT_EQ(back.alignment->created_utc, "2026-12-21T16:30:00Z");
  EXPECT_EQ(calibration_to_text(back), text);
  // With temperature terms too: still version 3, both kept.
  Calibration both = with_alignment();
  both.temperature = TemperatureModel{};
  const Calibration both_back = parse_calibration(calibration_to_text(both), "cal.json");
  EXPECT_TRUE(both_back.alignment && both_back.temperature);
  // The correction is R M (p - b).
  const Eigen::Vector3d p(33000.0, 33500.0, 36000.0);
  EXPECT_LT((back.apply(p) - c.alignment->rotation * c.matrix * (p - c.bias)).norm(), 1e-12);
}

TEST(CalibrationJsonAlignment, ARotationThatIsNoRotationIsRefusedNamingTheField) {
  const Calibration c = with_alignment();
  const json scaled = json::array(
      {json::array({1.01, 0.0, 0.0}), json::array({0.0, 1.0, 0.0}), json::array({0.0, 0.0, 1.0})});
  const json mirrored = json::array(
      {json::array({1.0, 0.0, 0.0}), json::array({0.0, 1.0, 0.0}), json::array({0.0, 0.0, -1.0})});
  const json short_row = json::array(
      {json::array({1.0, 0.0}), json::array({0.0, 1.0, 0.0}), json::array({0.0, 0.0, 1.0})});
  const json bad_axis = "+z";
  EXPECT_NE(load_error(alignment_text_with(c, "/alignment/rotation", &scaled))
                .find("cal.json: field 'alignment'.'rotation': not a rotation: not orthonormal"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(c, "/alignment/rotation", &mirrored))
                .find("field 'alignment'.'rotation': not a rotation: determinant -1"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(c, "/alignment/rotation", &short_row))
                .find("field 'alignment'.'rotation'[0]"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(c, "/alignment/rotation", nullptr))
                .find("field 'alignment'.'rotation': missing"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(c, "/alignment/heading_from", &bad_axis))
                .find("field 'alignment'.'heading_from'"),
            std::string::npos);
}

TEST(CalibrationJsonAlignment, VersionsThatCannotHoldAnAlignmentRefuseIt) {
  // A version 2 reader refuses version 3 by its number; this reader refuses an alignment in a
  // version 1 or 2 file (never read as the chip's frame) and a version 3 file without one.
  const json v2 = 2, v1 = 1;
  Calibration c = with_alignment();
  c.temperature = TemperatureModel{};
  EXPECT_NE(load_error(alignment_text_with(c, "/version", &v2))
                .find("field 'alignment': only version 3 files have an alignment"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(with_alignment(), "/version", &v1))
                .find("field 'alignment': only version 3"),
            std::string::npos);
  EXPECT_NE(load_error(alignment_text_with(with_alignment(), "/alignment", nullptr))
                .find("field 'alignment': missing (required in version 3)"),
            std::string::npos);
}

}  // namespace
}  // namespace accelcal::io
