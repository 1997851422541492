#include "daemon/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/gravity.hpp"
#include "daemon/peer_access.hpp"
#include "io/calibration_file.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/input_limits.hpp"
#include "io/whole_file.hpp"
#include "sensor/mpu6050.hpp"

namespace accelcal::daemon {

namespace {

// "file:line:col" of a node; a node from an -o override names the override (its source path,
// see apply_override), not the file.
std::string where(const Config& config, const toml::source_region& src) {
  const std::string file = src.path                ? *src.path
                           : config.source.empty() ? std::string("<override>")
                                                   : config.source;
  if (src.begin.line == 0)
    return file;
  return fmt::format("{}:{}:{}", file, src.begin.line, src.begin.column);
}

std::string where(const Config& config, const toml::node& node) {
  return where(config, node.source());
}

// Reads the keys of one table, checking each key's type and refusing unknown keys (a typo in
// a key must not silently leave its default).
class TableReader {
 public:
  TableReader(const Config& config, const toml::table* table, std::string name)
      : config_(config), table_(table), name_(std::move(name)) {}

  template <typename T>
  void read(const char* key, T& out) {
    seen_.insert(key);
    if (table_ == nullptr)
      return;
    const toml::node* node = table_->get(key);
    if (node == nullptr)
      return;
    if constexpr (std::is_same_v<T, bool>) {
      if (auto v = node->value_exact<bool>())
        out = *v;
      else
        fail(*node, key, "must be true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (auto v = node->value_exact<std::string>())
        out = *v;
      else
        fail(*node, key, "must be a string");
    } else if constexpr (std::is_floating_point_v<T>) {
      auto v = node->value<double>();  // integers are accepted for floats
      if (!v || !std::isfinite(*v) || !(node->is_integer() || node->is_floating_point()))
        fail(*node, key, "must be a number");
      out = static_cast<T>(*v);
    } else {
      // Checked in the key's own type: 4294967296 must not become 0 in an int.
      auto v = node->value_exact<std::int64_t>();
      if (!v)
        fail(*node, key, "must be an integer");
      if (*v < 0 && std::is_unsigned_v<T>)
        fail(*node, key, "must not be negative");
      if (!std::in_range<T>(*v))
        fail(*node, key,
             fmt::format("{} is out of range (at most {})", *v, std::numeric_limits<T>::max()));
      out = static_cast<T>(*v);
    }
  }

  template <typename T>
  void read(const char* key, std::optional<T>& out) {
    if (table_ != nullptr && table_->get(key) != nullptr) {
      T value{};
      read(key, value);
      out = value;
    } else {
      seen_.insert(key);
    }
  }

  // A number that must lie in [lo, hi], checked on the value as written (before any
  // conversion to the key's type).
  template <typename T>
  void read_range(const char* key, T& out, double lo, double hi) {
    const toml::node* n = table_ == nullptr ? nullptr : table_->get(key);
    if (n != nullptr && (n->is_integer() || n->is_floating_point())) {
      const double v = n->value<double>().value_or(std::nan(""));
      if (!(v >= lo && v <= hi)) {
        const std::string written = n->is_integer()
                                        ? std::to_string(*n->value_exact<std::int64_t>())
                                        : fmt::format("{}", v);
        fail(*n, key, fmt::format("must be in [{}, {}], got {}", lo, hi, written));
      }
    }
    read(key, out);
  }

  void read_choice(const char* key, std::string& out, std::initializer_list<const char*> choices) {
    read(key, out);
    for (const char* c : choices) {
      if (out == c)
        return;
    }
    std::string list;
    for (const char* c : choices)
      list += (list.empty() ? "" : ", ") + std::string(c);
    fail(table_ != nullptr && table_->get(key) ? *table_->get(key) : dummy_, key,
         fmt::format("\"{}\" is not one of: {}", out, list));
  }

  const toml::node* node(const char* key) {
    seen_.insert(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }

  // Fails on the first key that no read() asked for.
  void finish() const {
    if (table_ == nullptr)
      return;
    for (const auto& [key, value] : *table_) {
      if (seen_.count(std::string(key.str())) == 0)
        throw Error(where(config_, key.source().begin.line ? key.source() : value.source()),
                    fmt::format("unknown key '{}' in [{}]", key.str(), name_));
    }
  }

  [[noreturn]] void fail(const toml::node& node, const char* key, const std::string& what) const {
    throw Error(where(config_, node), fmt::format("[{}] {}: {}", name_, key, what));
  }

 private:
  const Config& config_;
  const toml::table* table_;
  std::string name_;
  std::set<std::string> seen_;
  toml::value<bool> dummy_{false};
};

const toml::table* subtable(const Config& config, const toml::table& root, const char* name) {
  const toml::node* node = root.get(name);
  if (node == nullptr)
    return nullptr;
  if (!node->is_table())
    throw Error(where(config, *node), fmt::format("'{}' must be a table ([{}])", name, name));
  return node->as_table();
}

void read_sensor(const Config& c, const toml::table* t, SensorConfig& s) {
  TableReader r(c, t, "sensor");
  r.read_choice("kind", s.kind, {"mpu6050", "sim"});
  r.read("bus", s.bus);
  r.read_range("address", s.address, 0x08, 0x77);
  r.read("range_g", s.range_g);
  if (s.range_g != 2 && s.range_g != 4 && s.range_g != 8 && s.range_g != 16)
    r.fail(*t->get("range_g"), "range_g", "must be 2, 4, 8 or 16");
  r.read("dlpf_hz", s.dlpf_hz);
  if (std::set<int>{0, 184, 94, 44, 21, 10, 5}.count(s.dlpf_hz) == 0)
    r.fail(*t->get("dlpf_hz"), "dlpf_hz", "must be 0 (automatic), 184, 94, 44, 21, 10 or 5");
  // The driver's own limits (a rate it refuses must not pass --check-config).
  r.read_range("rate_hz", s.rate_hz, sensor::Mpu6050Config::kMinRateHz,
               sensor::Mpu6050Config::kMaxRateHz);
  r.read("fifo", s.fifo);
  r.read("gyro", s.gyro);
  r.read("gyro_range_dps", s.gyro_range_dps);
  if (std::set<int>{250, 500, 1000, 2000}.count(s.gyro_range_dps) == 0)
    r.fail(*t->get("gyro_range_dps"), "gyro_range_dps", "must be 250, 500, 1000 or 2000");
  r.read_range("poll_hz", s.poll_hz, 0.0, 10000.0);
  r.finish();
}

void read_sim(const Config& c, const toml::table* t, SimConfig& s) {
  TableReader r(c, t, "sim");
  r.read("truth", s.truth);
  r.read("seed", s.seed);
  r.read_range("noise_g", s.noise_g, 0.0, 1.0);
  r.read_range("gyro_noise_dps", s.gyro_noise_dps, 0.0, 10.0);
  r.read_choice("operator", s.operator_mode, {"guided", "faces", "random", "still"});
  r.read_range("poses", s.poses, 1, 1000);
  r.read_range("hold_s", s.hold_s, 0.1, 3600.0);
  r.read_range("turn_s", s.turn_s, 0.05, 60.0);
  r.read("hand_held", s.hand_held);
  r.read_range("time_scale", s.time_scale, 0.01, 1000.0);
  r.read_choice("temperature_coefficients", s.temperature_coefficients, {"none", "datasheet"});
  r.read_choice("temperature_profile", s.temperature_profile, {"constant", "ramp", "warm-up"});
  r.read_range("temp_start_c", s.temp_start_c, -40.0, 85.0);
  r.read_range("temp_end_c", s.temp_end_c, -40.0, 85.0);
  r.read_range("temp_tau_s", s.temp_tau_s, 1.0, 1e6);
  r.read_range("temp_ramp_s", s.temp_ramp_s, 1.0, 1e6);
  r.read_range("mount_roll_deg", s.mount_roll_deg, -180.0, 180.0);
  r.read_range("mount_pitch_deg", s.mount_pitch_deg, -90.0, 90.0);
  r.read_range("mount_yaw_deg", s.mount_yaw_deg, -180.0, 180.0);
  r.read_range("max_tilt_deg", s.max_tilt_deg, 0.0, 180.0);
  r.read_choice("idle", s.idle, {"still", "moving"});
  if (const toml::node* faults = r.node("fault")) {
    const toml::array* list = faults->as_array();
    if (list == nullptr)
      r.fail(*faults, "fault", "must be an array of tables ([[sim.fault]])");
    for (const toml::node& item : *list) {
      if (!item.is_table())
        r.fail(item, "fault", "each entry must be a table");
      SimFault fault;
      TableReader fr(c, item.as_table(), "sim.fault");
      fr.read_choice("kind", fault.kind, {"disconnect"});
      fr.read_range("at_s", fault.at_s, 0.0, 1e9);
      fr.read_range("duration_s", fault.duration_s, 0.0, 1e9);
      fr.finish();
      s.faults.push_back(fault);
    }
  }
  r.finish();
}

void read_calibration(const Config& c, const toml::table* t, CalibrationConfig& s) {
  TableReader r(c, t, "calibration");
  r.read_choice("model", s.model, {"auto", "full", "bias-scale", "paper"});
  r.read_range("min_orientations", s.min_orientations, 3, 100);
  r.read_range("distinct_angle_deg", s.distinct_angle_deg, 1.0, 90.0);
  r.read_range("still_s", s.still_s, 0.1, 60.0);
  r.read_range("target_error_mg", s.target_error_mg, 0.0, 1000.0);
  r.read_range("max_orientations", s.max_orientations, 3, 1000);
  r.read_range("timeout_s", s.timeout_s, 1.0, 1e6);
  r.read("start_when_uncalibrated", s.start_when_uncalibrated);
  r.read("gravity_mps2", s.gravity_mps2);
  if (s.gravity_mps2 && (*s.gravity_mps2 < 9.7 || *s.gravity_mps2 > 9.9))
    r.fail(*t->get("gravity_mps2"), "gravity_mps2", "must be in [9.7, 9.9] (Earth's surface)");
  r.read("latitude_deg", s.latitude_deg);
  if (s.latitude_deg && std::abs(*s.latitude_deg) > 90.0)
    r.fail(*t->get("latitude_deg"), "latitude_deg", "must be in [-90, 90]");
  r.read_range("height_m", s.height_m, -12000.0, 100000.0);
  r.read("state_directory", s.state_directory);
  if (s.state_directory.empty())
    r.fail(*t->get("state_directory"), "state_directory", "must not be empty");
  r.read_range("history", s.history, 0, 1000);
  r.read_range("max_residual_rms_mg", s.max_residual_rms_mg, 0.0, 1000.0);
  r.read_range("max_predicted_error_mg", s.max_predicted_error_mg, 0.0, 1000.0);
  r.read("reachable_tilt_deg", s.reachable_tilt_deg);
  // 90 and beyond is no limit a carrier has (a hemisphere and more): every direction, 0, then.
  if (!(s.reachable_tilt_deg == 0.0 || (s.reachable_tilt_deg > 0.0 && s.reachable_tilt_deg < 90.0)))
    r.fail(*t->get("reachable_tilt_deg"), "reachable_tilt_deg",
           fmt::format("must be 0 (every direction) or between 0 and 90 degrees, got {}",
                       s.reachable_tilt_deg));
  r.read_range("reachable_hold_s", s.reachable_hold_s, 0.1, 600.0);
  r.read_range("level_still_s", s.level_still_s, 0.5, 60.0);
  r.read_range("level_timeout_s", s.level_timeout_s, 1.0, 3600.0);
  r.finish();
}

void read_health(const Config& c, const toml::table* t, HealthConfig& s) {
  TableReader r(c, t, "health");
  r.read("enabled", s.enabled);
  r.read_range("window_s", s.check.window_s, 1.0, 3600.0);
  r.read("refine", s.refine);
  r.read_range("refine_temp_bucket_c", s.refine_temp_bucket_c, 1.0, 50.0);
  r.read_range("refine_min_improvement", s.refine_min_improvement, 0.0, 0.9);
  r.read_range("degraded_sigmas", s.check.degraded_sigmas, 1.0, 100.0);
  r.read_range("recalibrate_sigmas", s.check.recalibrate_sigmas, 1.0, 100.0);
  if (s.check.recalibrate_sigmas < s.check.degraded_sigmas) {
    const toml::node* n = t->get("recalibrate_sigmas");
    r.fail(n != nullptr ? *n : *t->get("degraded_sigmas"), "recalibrate_sigmas",
           fmt::format("{} is below degraded_sigmas ({}): recalibrate must be the stronger verdict",
                       s.check.recalibrate_sigmas, s.check.degraded_sigmas));
  }
  r.read_range("recalibrate_windows", s.check.recalibrate_windows, 1, 1000);
  r.read_range("max_predicted_error_mg", s.check.max_predicted_error_mg, 0.01, 1000.0);
  r.finish();
}

void read_socket(const Config& c, const toml::table* t, SocketConfig& s) {
  TableReader r(c, t, "socket");
  r.read("path", s.path);
  if (s.path.empty() || s.path.size() >= 108)
    r.fail(t && t->get("path") ? *t->get("path") : *t, "path", "must be a path of 1 to 107 bytes");
  if (const toml::node* mode = r.node("mode")) {
    // "0660" as a string (TOML has no leading-zero integers) or 0o660.
    if (auto text = mode->value_exact<std::string>()) {
      std::size_t used = 0;
      unsigned long value = 0;
      try {
        value = std::stoul(*text, &used, 8);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != text->size() || value > 0777)
        r.fail(*mode, "mode", "must be octal permissions such as \"0660\"");
      s.mode = static_cast<unsigned>(value);
    } else if (auto number = mode->value_exact<std::int64_t>();
               number && *number >= 0 && *number <= 0777) {
      s.mode = static_cast<unsigned>(*number);
    } else {
      r.fail(*mode, "mode", "must be octal permissions such as \"0660\" or 0o660");
    }
  }
  r.read("group", s.group);
  if (!s.group.empty()) {
    // The lookup the server makes at start (an unknown group stops the start).
    try {
      (void)PeerPolicy(s.group);
    } catch (const Error&) {
      r.fail(*t->get("group"), "group", "no group named \"" + s.group + "\" on this system");
    }
  }
  r.read_range("max_clients", s.max_clients, 1, 4096);
  r.read_range("max_line", s.max_line, 64, 1 << 20);
  r.read_range("queue_messages", s.queue_messages, 8, 1 << 20);
  r.read_range("drop_limit", s.drop_limit, 1, 1e12);
  r.read("io_uring", s.io_uring);
  r.finish();
}

void read_logging(const Config& c, const toml::table* t, LoggingConfig& s) {
  TableReader r(c, t, "logging");
  r.read_choice("level", s.level, {"trace", "debug", "info", "warn", "error", "off"});
  r.finish();
}

// Moves every key of `from` into `into`, merging tables key by key (the nodes keep their
// source positions: toml++ copies drop them).
void merge(toml::table& into, toml::table&& from) {
  for (auto&& [key, value] : from) {
    toml::table* mine = into.get_as<toml::table>(key);
    if (mine != nullptr && value.is_table()) {
      merge(*mine, std::move(*value.as_table()));
      continue;
    }
    into.insert_or_assign(key, std::move(value));
  }
}

// "sensor.kind=sim" -> root["sensor"]["kind"] = "sim". The assignment is read as TOML (a dotted
// key) so a bad value points at its column in the override; a value that is not TOML is taken
// as a string (bare words). Every node it adds carries the source "override '...'".
void apply_override(toml::table& root, const std::string& assignment) {
  const std::string label = "override '" + assignment + "'";
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw Error(label, "expected section.key=value");
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view(assignment), std::string_view(label));
  } catch (const toml::parse_error&) {
    std::string quoted = assignment.substr(0, eq) + "=\"";
    for (const char ch : assignment.substr(eq + 1)) {
      if (ch == '"' || ch == '\\')
        quoted += '\\';
      quoted += ch;
    }
    quoted += '"';
    try {
      parsed = toml::parse(std::string_view(quoted), std::string_view(label));
    } catch (const toml::parse_error& e) {
      throw Error(label, "cannot be read as section.key=value: " + std::string(e.description()));
    }
  }
  for (auto&& [section, value] : parsed) {
    const toml::node* existing = root.get(section);
    if (existing != nullptr && !existing->is_table())
      throw Error(label, "'" + std::string(section.str()) + "' is not a table");
  }
  merge(root, std::move(parsed));
}

}  // namespace

double Config::gravity() const {
  if (calibration.gravity_mps2)
    return *calibration.gravity_mps2;
  if (calibration.latitude_deg)
    return wgs84_gravity(*calibration.latitude_deg, calibration.height_m);
  return kStandardGravity;
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty())
    return parse_config({}, "", overrides);
  // A directory, a device (/dev/zero) or a FIFO is refused by type, a huge file by size;
  // neither silently means "defaults".
  return parse_config(io::read_whole_file(path, io::kMaxConfigFileBytes), path, overrides);
}

Config parse_config(std::string_view text, const std::string& source,
                    const std::vector<std::string>& overrides) {
  Config config;
  config.source = source;
  toml::table root;
  if (!source.empty()) {
    try {
      root = toml::parse(text, std::string_view(source));
    } catch (const toml::parse_error& e) {
      const auto& src = e.source();
      throw Error(fmt::format("{}:{}:{}", source, src.begin.line, src.begin.column),
                  std::string(e.description()));
    }
  }
  for (const auto& assignment : overrides)
    apply_override(root, assignment);

  const std::set<std::string> sections{"sensor", "sim",     "calibration", "health",
                                       "socket", "logging", "gpio"};
  for (const auto& [key, value] : root) {
    if (sections.count(std::string(key.str())) == 0)
      throw Error(where(config, key.source().begin.line ? key.source() : value.source()),
                  fmt::format("unknown section [{}]", key.str()));
  }
  read_sensor(config, subtable(config, root, "sensor"), config.sensor);
  read_sim(config, subtable(config, root, "sim"), config.sim);
  read_calibration(config, subtable(config, root, "calibration"), config.calibration);
  read_health(config, subtable(config, root, "health"), config.health);
  read_socket(config, subtable(config, root, "socket"), config.socket);
  read_logging(config, subtable(config, root, "logging"), config.logging);
  if (subtable(config, root, "gpio") != nullptr) {
    // Moved, not copied: a copied toml node loses its source position ([gpio] errors would
    // point at file:0:0).
    config.gpio = std::make_shared<const toml::table>(std::move(*root.get_as<toml::table>("gpio")));
  }
  // The file the simulated sensor loads at start: a missing or bad one must fail here too.
  if (config.sensor.kind == "sim" && !config.sim.truth.empty()) {
    const std::string at = where(config, *root.at_path("sim.truth").node());
    bool in_g = false;
    try {
      in_g = io::load_calibration(config.sim.truth).input_units == InputUnits::kG;
      if (const auto gyro = io::load_gyro_calibration(config.sim.truth);
          gyro && gyro->input_units != GyroUnits::kDegPerS &&
          gyro->input_units != GyroUnits::kRadPerS)
        throw Error("gyro", "input_units must be \"deg/s\" or \"rad/s\"");
    } catch (const Error& e) {
      throw Error(at, std::string("[sim] truth: ") + e.what());
    }
    if (!in_g)
      throw Error(at, "[sim] truth: must be a calibration in input units \"g\"");
  }
  if (config.sim.time_scale != 1.0 && config.sensor.kind != "sim") {
    const toml::node* node = root.at_path("sim.time_scale").node();
    throw Error(node != nullptr ? where(config, *node) : config.source,
                "[sim] time_scale applies only to [sensor] kind = \"sim\"");
  }
  return config;
}

double asked_hold_s(const CalibrationConfig& c) {
  return c.reachable_tilt_deg > 0.0 ? std::max(c.still_s, c.reachable_hold_s) : c.still_s;
}

}  // namespace accelcal::daemon
