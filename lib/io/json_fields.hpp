// Checked access to the fields of a parsed JSON document: each accessor takes the field's path
// (as shown in messages: 'matrix'[1][2], 'quality'.'residual_rms_mg') and throws
// io::FormatError naming the file, that path, what was expected and what was found.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <string_view>

namespace accelcal::io::json_fields {

// The JSON document `text` (from file `source`): through accelcal::parse_json_text, so any
// failure (a syntax error, a number out of range) is an io::FormatError at source:line:column.
nlohmann::json parse_document(std::string_view text, const std::string& source);

// A field's path and the file it belongs to.
struct Place {
  const std::string* source = nullptr;
  std::string path;  // empty for the document itself

  Place key(const std::string& name) const;  // 'a'.'b'
  Place index(std::size_t i) const;          // 'a'[3]
  [[noreturn]] void fail(const std::string& what) const;
};

// A short description of a value for messages: null, true, 12.5, "text", an object, ...
std::string describe(const nlohmann::json& value);

const nlohmann::json& require(const nlohmann::json& object, const std::string& name,
                              const Place& object_place);
const nlohmann::json* optional(const nlohmann::json& object, const std::string& name);

void expect_object(const nlohmann::json& j, const Place& place);
double finite_number(const nlohmann::json& j, const Place& place);
long long integer(const nlohmann::json& j, const Place& place, long long min, long long max);
bool boolean(const nlohmann::json& j, const Place& place);
std::string string(const nlohmann::json& j, const Place& place);
// An array of exactly `n` entries (any n when n is npos); returns its size.
std::size_t array(const nlohmann::json& j, const Place& place, std::size_t n = std::string::npos);

Eigen::Vector3d vector3(const nlohmann::json& j, const Place& place);
Eigen::Matrix3d matrix3(const nlohmann::json& j, const Place& place);
Eigen::VectorXd vector(const nlohmann::json& j, const Place& place, std::size_t n);
Eigen::MatrixXd square_matrix(const nlohmann::json& j, const Place& place, std::size_t n);

}  // namespace accelcal::io::json_fields
