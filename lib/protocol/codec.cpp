#include "protocol/codec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <type_traits>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/json_text.hpp"

namespace accelcal::protocol {

namespace {

using nlohmann::json;

// The protocol's rule: a field without a value is left out, never null. nlohmann writes a
// non-finite double as null, so an optional number that is not finite (an "unbounded"
// predicted error) is left out too.
bool finite(double v) {
  return std::isfinite(v);
}
bool finite(const Vector3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
template <typename T>
bool finite(const T&) {
  return true;
}

template <typename T>
void put_optional(json& j, const char* key, const std::optional<T>& value) {
  if (value && finite(*value))
    j[key] = *value;
}

json to_json(const Version& m) {
  return {{"class", "VERSION"},
          {"release", m.release},
          {"proto_major", m.proto_major},
          {"proto_minor", m.proto_minor}};
}

json counters_object(const std::vector<std::pair<std::string, std::uint64_t>>& counters) {
  json j = json::object();
  for (const auto& [name, value] : counters)
    j[name] = value;
  return j;
}

json health_object(const Health& m) {
  json j{{"verdict", m.verdict},     {"why", m.why},         {"residual_mg", m.residual_mg},
         {"spread_mg", m.spread_mg}, {"samples", m.samples}, {"time", m.time_unix_s}};
  put_optional(j, "temp_c", m.temp_c);
  put_optional(j, "predicted_error_mg", m.predicted_error_mg);
  put_optional(j, "gyro_bias_dps", m.gyro_bias_dps);
  return j;
}

json to_json(const Health& m) {
  json j = health_object(m);
  j["class"] = "HEALTH";
  return j;
}

json to_json(const Status& m) {
  json j{{"class", "STATUS"},
         {"state", m.state},
         {"sensor", m.sensor},
         {"sensor_kind", m.sensor_kind},
         {"calibrated", m.calibrated},
         {"rate_hz", m.rate_hz},
         {"samples", m.samples},
         {"sensor_errors", m.sensor_errors},
         {"sensor_resets", m.sensor_resets},
         {"clients", m.clients}};
  if (!m.driver.empty())
    j["driver"] = counters_object(m.driver);
  if (!m.server.empty())
    j["server"] = counters_object(m.server);
  put_optional(j, "predicted_error_mg", m.predicted_error_mg);
  put_optional(j, "calibration_created", m.calibration_created_utc);
  put_optional(j, "calibration_note", m.calibration_note);
  put_optional(j, "message", m.message);
  if (m.health)
    j["health"] = health_object(*m.health);
  return j;
}

json to_json(const CalProgress& m) {
  json j{{"class", "CAL_PROGRESS"},
         {"event", m.event},
         {"orientations", m.orientations},
         {"min_orientations", m.min_orientations},
         {"hold_progress", m.hold_progress}};
  put_optional(j, "predicted_error_mg", m.predicted_error_mg);
  put_optional(j, "target_error_mg", m.target_error_mg);
  put_optional(j, "reachable_predicted_error_mg", m.reachable_predicted_error_mg);
  put_optional(j, "reachable_tilt_deg", m.reachable_tilt_deg);
  put_optional(j, "prior_dominated", m.prior_dominated);
  put_optional(j, "gravity", m.gravity);
  put_optional(j, "next", m.next_orientation);
  put_optional(j, "next_hint", m.next_hint);
  put_optional(j, "elapsed_s", m.elapsed_s);
  put_optional(j, "message", m.message);
  return j;
}

json to_json(const CalResult& m) {
  json j{{"class", "CAL_RESULT"}, {"accepted", m.accepted}, {"reason", m.reason}};
  if (!m.calibration.is_null())
    j["calibration"] = m.calibration;
  return j;
}

json to_json(const CalibrationInfo& m) {
  json j{{"class", "CALIBRATION"}};
  if (!m.calibration.is_null())
    j["calibration"] = m.calibration;
  put_optional(j, "path", m.path);
  return j;
}

json to_json(const History& m) {
  json entries = json::array();
  for (const HistoryItem& e : m.entries) {
    json item{{"number", e.number}, {"path", e.path}};
    if (e.error) {
      item["error"] = *e.error;
    } else {
      put_optional(item, "created_utc", e.created_utc);
      put_optional(item, "predicted_error_mg", e.predicted_error_mg);
      put_optional(item, "residual_rms_mg", e.residual_rms_mg);
      item["orientations"] = e.orientations;
      put_optional(item, "temp_c", e.temp_c);
    }
    entries.push_back(std::move(item));
  }
  return {{"class", "HISTORY"}, {"entries", std::move(entries)}};
}

// A record version in WATCH: false, true (version 1, what a client before 1.6 reads) or 2.
json record_version_json(int version) {
  return version <= kBinaryRecordV1 ? json(version == kBinaryRecordV1) : json(version);
}

int record_version_from(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end())
    return 0;  // "shm" came with protocol 1.1: a 1.0 daemon leaves it out
  if (it->is_boolean())
    return it->get<bool>() ? kBinaryRecordV1 : 0;
  if (it->is_number_integer() && it->get<std::int64_t>() >= 0 &&
      it->get<std::int64_t>() <= kBinaryRecordV2)
    return it->get<int>();
  throw Error(fmt::format("WATCH field '{}'", key), "must be true, false, 1 or 2");
}

json to_json(const Watch& m) {
  return {{"class", "WATCH"},
          {"enable", m.enable},
          {"raw", m.raw},
          {"binary", record_version_json(m.binary)},
          {"shm", record_version_json(m.shm)},
          {"tilt", m.tilt}};
}

json to_json(const Level& m) {
  json j{{"class", "LEVEL"}, {"event", m.event}};
  put_optional(j, "message", m.message);
  put_optional(j, "roll_deg", m.roll_deg);
  put_optional(j, "pitch_deg", m.pitch_deg);
  put_optional(j, "yaw_deg", m.yaw_deg);
  return j;
}

json to_json(const SampleRing& m) {
  return {{"class", "SAMPLE_RING"},
          {"capacity", m.capacity},
          {"record_size", m.record_size},
          {"bytes", m.bytes}};
}

json to_json(const Overflow& m) {
  return {{"class", "OVERFLOW"}, {"dropped", m.dropped}, {"total_dropped", m.total_dropped}};
}

json to_json(const ErrorMessage& m) {
  return {{"class", "ERROR"}, {"message", m.message}};
}

// Field access that names the class and field in its error. Numbers are checked against the
// range of the field's own type: nlohmann's get<int> of 4294967297 would silently give 1.
template <typename T>
T field(const json& j, const char* cls, const char* key) {
  const auto it = j.find(key);
  if (it == j.end())
    throw Error(fmt::format("{} field '{}'", cls, key), "missing");
  const auto wrong = [&](const std::string& what) {
    return Error(fmt::format("{} field '{}'", cls, key), what);
  };
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (it->is_number_unsigned()) {
      const auto u = it->template get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
        throw wrong(fmt::format("{} is out of range", u));
      return static_cast<T>(u);
    }
    if (it->is_number_integer()) {
      const auto v = it->template get<std::int64_t>();
      if (!std::in_range<T>(v))
        throw wrong(fmt::format("{} is out of range", v));
      return static_cast<T>(v);
    }
    throw wrong(fmt::format("wrong type ({}, expected an integer)", it->type_name()));
  } else {
    try {
      return it->template get<T>();
    } catch (const json::exception&) {
      throw wrong(fmt::format("wrong type ({})", it->type_name()));
    }
  }
}

template <typename T>
std::optional<T> optional_field(const json& j, const char* cls, const char* key) {
  // null is read as absent: daemons up to 0.1.0 sent "predicted_error_mg":null for an
  // unbounded prediction.
  const auto it = j.find(key);
  if (it == j.end() || it->is_null())
    return std::nullopt;
  return field<T>(j, cls, key);
}

Sample sample_from(const json& j) {
  Sample s;
  s.seq = field<std::uint64_t>(j, "SAMPLE", "seq");
  // A monotonic time in seconds that fits in int64 nanoseconds (292 years).
  const double t_mono = field<double>(j, "SAMPLE", "t_mono");
  if (!(t_mono >= 0.0 && t_mono < 9.2e9))
    throw Error("SAMPLE field 't_mono'", fmt::format("{} s is out of range", t_mono));
  s.t_mono_ns = std::llround(t_mono * 1e9);
  s.time_unix_s = field<double>(j, "SAMPLE", "time");
  s.acc_mps2 = field<Vector3>(j, "SAMPLE", "acc");
  s.raw_g = optional_field<Vector3>(j, "SAMPLE", "raw");
  s.temp_c = optional_field<double>(j, "SAMPLE", "temp_c");
  s.gyro_rad_s = optional_field<Vector3>(j, "SAMPLE", "gyro");
  s.gyro_raw_rad_s = optional_field<Vector3>(j, "SAMPLE", "gyro_raw");
  s.calibrated = field<bool>(j, "SAMPLE", "calibrated");
  s.roll_deg = optional_field<double>(j, "SAMPLE", "roll_deg");
  s.pitch_deg = optional_field<double>(j, "SAMPLE", "pitch_deg");
  return s;
}

// {"name": integer, ...}: every value a non-negative integer.
std::vector<std::pair<std::string, std::uint64_t>> counters_from(const json& j, const char* key) {
  std::vector<std::pair<std::string, std::uint64_t>> counters;
  const auto it = j.find(key);
  if (it == j.end())
    return counters;
  if (!it->is_object())
    throw Error(fmt::format("STATUS field '{}'", key),
                fmt::format("wrong type ({}, expected an object)", it->type_name()));
  const std::string cls = fmt::format("STATUS {}", key);
  for (const auto& [name, value] : it->items())
    counters.emplace_back(name, field<std::uint64_t>(*it, cls.c_str(), name.c_str()));
  return counters;
}

Health health_from(const json& j, const char* c) {
  Health h;
  h.verdict = field<std::string>(j, c, "verdict");
  h.why = field<std::string>(j, c, "why");
  h.residual_mg = field<double>(j, c, "residual_mg");
  h.spread_mg = field<double>(j, c, "spread_mg");
  h.samples = field<std::uint64_t>(j, c, "samples");
  h.time_unix_s = field<double>(j, c, "time");
  h.temp_c = optional_field<double>(j, c, "temp_c");
  h.predicted_error_mg = optional_field<double>(j, c, "predicted_error_mg");
  h.gyro_bias_dps = optional_field<Vector3>(j, c, "gyro_bias_dps");
  return h;
}

Status status_from(const json& j) {
  Status s;
  s.state = field<std::string>(j, "STATUS", "state");
  s.sensor = field<std::string>(j, "STATUS", "sensor");
  s.sensor_kind = field<std::string>(j, "STATUS", "sensor_kind");
  s.calibrated = field<bool>(j, "STATUS", "calibrated");
  s.rate_hz = field<double>(j, "STATUS", "rate_hz");
  s.samples = field<std::uint64_t>(j, "STATUS", "samples");
  s.sensor_errors = field<std::uint64_t>(j, "STATUS", "sensor_errors");
  s.sensor_resets = field<std::uint64_t>(j, "STATUS", "sensor_resets");
  s.clients = field<int>(j, "STATUS", "clients");
  s.driver = counters_from(j, "driver");
  s.server = counters_from(j, "server");
  s.predicted_error_mg = optional_field<double>(j, "STATUS", "predicted_error_mg");
  s.calibration_created_utc = optional_field<std::string>(j, "STATUS", "calibration_created");
  s.calibration_note = optional_field<std::string>(j, "STATUS", "calibration_note");
  s.message = optional_field<std::string>(j, "STATUS", "message");
  if (const auto it = j.find("health"); it != j.end() && !it->is_null()) {
    if (!it->is_object())
      throw Error("STATUS field 'health'",
                  fmt::format("wrong type ({}, expected an object)", it->type_name()));
    s.health = health_from(*it, "STATUS health");
  }
  return s;
}

CalProgress progress_from(const json& j) {
  constexpr const char* c = "CAL_PROGRESS";
  CalProgress p;
  p.event = field<std::string>(j, c, "event");
  p.orientations = field<std::size_t>(j, c, "orientations");
  p.min_orientations = field<std::size_t>(j, c, "min_orientations");
  p.hold_progress = field<double>(j, c, "hold_progress");
  p.predicted_error_mg = optional_field<double>(j, c, "predicted_error_mg");
  p.target_error_mg = optional_field<double>(j, c, "target_error_mg");
  p.reachable_predicted_error_mg = optional_field<double>(j, c, "reachable_predicted_error_mg");
  p.reachable_tilt_deg = optional_field<double>(j, c, "reachable_tilt_deg");
  p.prior_dominated = optional_field<std::vector<std::string>>(j, c, "prior_dominated");
  p.gravity = optional_field<Vector3>(j, c, "gravity");
  p.next_orientation = optional_field<Vector3>(j, c, "next");
  p.next_hint = optional_field<std::string>(j, c, "next_hint");
  p.elapsed_s = optional_field<double>(j, c, "elapsed_s");
  p.message = optional_field<std::string>(j, c, "message");
  return p;
}

History history_from(const json& j) {
  const auto it = j.find("entries");
  if (it == j.end() || !it->is_array())
    throw Error("HISTORY field 'entries'", "missing or not an array");
  History h;
  for (const json& e : *it) {
    if (!e.is_object())
      throw Error("HISTORY field 'entries'", "an entry is not an object");
    constexpr const char* c = "HISTORY entry";
    HistoryItem item;
    item.number = field<std::uint64_t>(e, c, "number");
    item.path = field<std::string>(e, c, "path");
    item.error = optional_field<std::string>(e, c, "error");
    item.created_utc = optional_field<std::string>(e, c, "created_utc");
    item.predicted_error_mg = optional_field<double>(e, c, "predicted_error_mg");
    item.residual_rms_mg = optional_field<double>(e, c, "residual_rms_mg");
    item.orientations = optional_field<std::uint64_t>(e, c, "orientations").value_or(0);
    item.temp_c = optional_field<double>(e, c, "temp_c");
    h.entries.push_back(std::move(item));
  }
  return h;
}

}  // namespace

void append_sample(const Sample& s, std::string& out, bool with_raw, bool with_tilt) {
  auto it = std::back_inserter(out);
  const auto mono_s = s.t_mono_ns / 1'000'000'000;
  const auto mono_frac = s.t_mono_ns % 1'000'000'000;
  it = fmt::format_to(it,
                      R"({{"class":"SAMPLE","seq":{},"t_mono":{}.{:09d},"time":{:.6f},)"
                      R"("acc":[{:.6f},{:.6f},{:.6f}])",
                      s.seq, mono_s, mono_frac, s.time_unix_s, s.acc_mps2[0], s.acc_mps2[1],
                      s.acc_mps2[2]);
  if (with_raw && s.raw_g)
    it = fmt::format_to(it, R"(,"raw":[{:.7f},{:.7f},{:.7f}])", (*s.raw_g)[0], (*s.raw_g)[1],
                        (*s.raw_g)[2]);
  if (s.temp_c && std::isfinite(*s.temp_c))
    it = fmt::format_to(it, R"(,"temp_c":{:.2f})", *s.temp_c);
  if (s.gyro_rad_s)
    it = fmt::format_to(it, R"(,"gyro":[{:.7f},{:.7f},{:.7f}])", (*s.gyro_rad_s)[0],
                        (*s.gyro_rad_s)[1], (*s.gyro_rad_s)[2]);
  if (with_raw && s.gyro_raw_rad_s)
    it = fmt::format_to(it, R"(,"gyro_raw":[{:.7f},{:.7f},{:.7f}])", (*s.gyro_raw_rad_s)[0],
                        (*s.gyro_raw_rad_s)[1], (*s.gyro_raw_rad_s)[2]);
  if (with_tilt && s.roll_deg && s.pitch_deg && std::isfinite(*s.roll_deg) &&
      std::isfinite(*s.pitch_deg))
    it = fmt::format_to(it, R"(,"roll_deg":{:.4f},"pitch_deg":{:.4f})", *s.roll_deg, *s.pitch_deg);
  fmt::format_to(it,
                 R"(,"calibrated":{}}})"
                 "\n",
                 s.calibrated);
}

std::string encode(const Message& message) {
  if (const auto* sample = std::get_if<Sample>(&message)) {
    std::string out;
    append_sample(*sample, out);
    return out;
  }
  return std::visit(
      [](const auto& m) -> std::string {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Sample>)
          return {};  // handled above
        else
          return to_json(m).dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
      },
      message);
}

Message decode(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
    line.remove_suffix(1);
  json j;
  try {
    j = parse_json_text(line);
  } catch (const JsonTextError& e) {
    throw Error(fmt::format("column {}", e.offset() + 1), "malformed JSON: " + e.reason());
  }
  if (!j.is_object())
    throw Error("column 1", "expected a JSON object");
  const auto cls = field<std::string>(j, "object", "class");
  if (cls == "VERSION")
    return Version{field<std::string>(j, "VERSION", "release"),
                   field<int>(j, "VERSION", "proto_major"),
                   field<int>(j, "VERSION", "proto_minor")};
  if (cls == "SAMPLE")
    return sample_from(j);
  if (cls == "STATUS")
    return status_from(j);
  if (cls == "CAL_PROGRESS")
    return progress_from(j);
  if (cls == "CAL_RESULT")
    return CalResult{field<bool>(j, "CAL_RESULT", "accepted"),
                     field<std::string>(j, "CAL_RESULT", "reason"), j.value("calibration", json())};
  if (cls == "CALIBRATION")
    return CalibrationInfo{j.value("calibration", json()),
                           optional_field<std::string>(j, "CALIBRATION", "path")};
  if (cls == "HISTORY")
    return history_from(j);
  if (cls == "WATCH")
    return Watch{field<bool>(j, "WATCH", "enable"), field<bool>(j, "WATCH", "raw"),
                 record_version_from(j, "binary"), record_version_from(j, "shm"),
                 optional_field<bool>(j, "WATCH", "tilt").value_or(false)};  // 1.3
  if (cls == "LEVEL")
    return Level{field<std::string>(j, "LEVEL", "event"),
                 optional_field<std::string>(j, "LEVEL", "message"),
                 optional_field<double>(j, "LEVEL", "roll_deg"),
                 optional_field<double>(j, "LEVEL", "pitch_deg"),
                 optional_field<double>(j, "LEVEL", "yaw_deg")};
  if (cls == "SAMPLE_RING")
    return SampleRing{field<std::uint32_t>(j, "SAMPLE_RING", "capacity"),
                      field<std::uint32_t>(j, "SAMPLE_RING", "record_size"),
                      field<std::uint64_t>(j, "SAMPLE_RING", "bytes")};
  if (cls == "OVERFLOW")
    return Overflow{field<std::uint64_t>(j, "OVERFLOW", "dropped"),
                    field<std::uint64_t>(j, "OVERFLOW", "total_dropped")};
  if (cls == "HEALTH")
    return health_from(j, "HEALTH");
  if (cls == "ERROR")
    return ErrorMessage{field<std::string>(j, "ERROR", "message")};
  throw Error("field 'class'", fmt::format("unknown class \"{}\"", cls));
}

}  // namespace accelcal::protocol
