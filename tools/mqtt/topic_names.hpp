// The topic tree: <prefix>/<board-id>/<leaf> (docs/mqtt.md), and the rules a prefix and a
// board id must follow so that every topic built from them is a valid MQTT topic name.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace accelcal::mqtt {

// Why `prefix` cannot be a topic prefix (empty, a wildcard '+'/'#', an empty level, a leading
// or trailing '/', a leading '$', a NUL or invalid UTF-8, too long), or nullopt when it can.
std::optional<std::string> prefix_problem(std::string_view prefix);
// Why `board_id` cannot be one topic level and a Home Assistant node id (it must be 1..64 of
// [A-Za-z0-9_-]), or nullopt.
std::optional<std::string> board_id_problem(std::string_view board_id);

class TopicNames {
 public:
  TopicNames(std::string prefix, std::string board_id);

  const std::string& board_id() const { return board_id_; }
  const std::string& base() const { return base_; }  // <prefix>/<board-id>
  std::string leaf(std::string_view name) const { return base_ + "/" + std::string(name); }

  std::string online() const { return leaf("online"); }
  std::string status() const { return leaf("status"); }
  std::string calibration() const { return leaf("calibration"); }
  std::string health() const { return leaf("health"); }
  std::string event() const { return leaf("event"); }
  std::string samples() const { return leaf("samples"); }
  std::string mean() const { return leaf("mean"); }
  std::string command() const { return leaf("command"); }

 private:
  std::string board_id_;
  std::string base_;
};

}  // namespace accelcal::mqtt
