#include "io/json_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "accelcal/json_text.hpp"
#include "io/format_error.hpp"

namespace accelcal::io::json_fields {

nlohmann::json parse_document(std::string_view text, const std::string& source) {
  try {
    return parse_json_text(text);
  } catch (const JsonTextError& e) {
    // The byte offset as line:column.
    const std::size_t offset = std::min(e.offset(), text.size());
    std::size_t line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < offset; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    throw FormatError(source, line, offset - line_start + 1, "invalid JSON: " + e.reason());
  }
}

Place Place::key(const std::string& name) const {
  return {source, path.empty() ? "'" + name + "'" : path + ".'" + name + "'"};
}
Place Place::index(std::size_t i) const {
  return {source, path + "[" + std::to_string(i) + "]"};
}
void Place::fail(const std::string& what) const {
  throw FormatError(*source, path, what);
}

std::string describe(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array of " + std::to_string(value.size());
    case nlohmann::json::value_t::string: {
      std::string s = value.get<std::string>();
      if (s.size() > 32)
        s = s.substr(0, 32) + "...";
      return "the string \"" + s + "\"";
    }
    default:
      return value.dump();
  }
}

const nlohmann::json& require(const nlohmann::json& object, const std::string& name,
                              const Place& object_place) {
  const auto it = object.find(name);
  if (it == object.end())
    object_place.key(name).fail("missing (this field is required)");
  return *it;
}

const nlohmann::json* optional(const nlohmann::json& object, const std::string& name) {
  const auto it = object.find(name);
  return it == object.end() ? nullptr : &*it;
}

void expect_object(const nlohmann::json& j, const Place& place) {
  if (!j.is_object())
    place.fail("expected an object, got " + describe(j));
}

double finite_number(const nlohmann::json& j, const Place& place) {
  if (!j.is_number())
    place.fail("expected a finite number, got " + describe(j));
  const double v = j.get<double>();
  if (!std::isfinite(v))
    place.fail("expected a finite number, got " + describe(j));
  return v;
}

long long integer(const nlohmann::json& j, const Place& place, long long min, long long max) {
  long long v = 0;
  if (j.is_number_unsigned()) {
    const auto u = j.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
      place.fail("integer out of range: " + j.dump());
    v = static_cast<long long>(u);
  } else if (j.is_number_integer()) {
    v = j.get<long long>();
  } else {
    place.fail("expected an integer, got " + describe(j));
  }
  if (v < min || v > max) {
    place.fail("expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
               "], got " + std::to_string(v));
  }
  return v;
}

bool boolean(const nlohmann::json& j, const Place& place) {
  if (!j.is_boolean())
    place.fail("expected true or false, got " + describe(j));
  return j.get<bool>();
}

std::string string(const nlohmann::json& j, const Place& place) {
  if (!j.is_string())
    place.fail("expected a string, got " + describe(j));
  return j.get<std::string>();
}

std::size_t array(const nlohmann::json& j, const Place& place, std::size_t n) {
  if (!j.is_array()) {
    place.fail(n == std::string::npos
                   ? "expected an array, got " + describe(j)
                   : "expected an array of " + std::to_string(n) + ", got " + describe(j));
  }
  if (n != std::string::npos && j.size() != n) {
    place.fail("expected an array of " + std::to_string(n) + ", got " + describe(j));
  }
  return j.size();
}

Eigen::Vector3d vector3(const nlohmann::json& j, const Place& place) {
  return vector(j, place, 3);
}

Eigen::VectorXd vector(const nlohmann::json& j, const Place& place, std::size_t n) {
  array(j, place, n);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i)
    v[static_cast<Eigen::Index>(i)] = finite_number(j[i], place.index(i));
  return v;
}

Eigen::Matrix3d matrix3(const nlohmann::json& j, const Place& place) {
  return square_matrix(j, place, 3);
}

Eigen::MatrixXd square_matrix(const nlohmann::json& j, const Place& place, std::size_t n) {
  array(j, place, n);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t r = 0; r < n; ++r) {
    const Eigen::VectorXd row = vector(j[r], place.index(r), n);
    m.row(static_cast<Eigen::Index>(r)) = row.transpose();
  }
  return m;
}

}  // namespace accelcal::io::json_fields
