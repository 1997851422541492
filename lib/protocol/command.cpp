#include "protocol/command.hpp"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/json_text.hpp"

namespace accelcal::protocol {

namespace {

// A record version as ?WATCH writes it: false, true (version 1, understood before 1.6) or 2.
std::string record_version_text(int version) {
  return version <= kBinaryRecordV1 ? (version == kBinaryRecordV1 ? "true" : "false")
                                    : std::to_string(version);
}

constexpr std::array<std::pair<CommandKind, std::string_view>, 10> kCommandNames{{
    {CommandKind::kWatch, "WATCH"},
    {CommandKind::kPoll, "POLL"},
    {CommandKind::kStatus, "STATUS"},
    {CommandKind::kCalibrate, "CALIBRATE"},
    {CommandKind::kFinish, "FINISH"},
    {CommandKind::kCancel, "CANCEL"},
    {CommandKind::kCalibration, "CALIBRATION"},
    {CommandKind::kLevel, "LEVEL"},
    {CommandKind::kHistory, "HISTORY"},
    {CommandKind::kRestore, "RESTORE"},
}};

bool is_name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}

Watch parse_watch(std::string_view body, std::size_t column) {
  nlohmann::json j;
  try {
    j = parse_json_text(body);
  } catch (const JsonTextError& e) {
    throw Error(fmt::format("column {}", column + e.offset()),
                "malformed JSON in ?WATCH: " + e.reason());
  }
  if (!j.is_object())
    throw Error(fmt::format("column {}", column), "?WATCH= expects a JSON object");
  Watch watch;
  watch.enable = true;  // gpsd: ?WATCH={} enables
  for (const auto& [key, value] : j.items()) {
    if (key == "binary" || key == "shm") {
      // A record version (1.6): true is 1 (ACS1, as before 1.6), 2 the records with the gyro.
      int& target = key == "binary" ? watch.binary : watch.shm;
      if (value.is_boolean())
        target = value.get<bool>() ? kBinaryRecordV1 : 0;
      else if (value.is_number_integer() && value.get<std::int64_t>() >= 0 &&
               value.get<std::int64_t>() <= kBinaryRecordV2)
        target = value.get<int>();
      else
        throw Error(fmt::format("?WATCH field '{}'", key),
                    "must be true, false, 1 or 2 (the record version: 2 carries the gyro)");
      continue;
    }
    bool* target = key == "enable" ? &watch.enable
                   : key == "raw"  ? &watch.raw
                   : key == "tilt" ? &watch.tilt
                                   : nullptr;
    if (target == nullptr)
      throw Error(fmt::format("?WATCH field '{}'", key),
                  "unknown (expected enable, raw, binary, shm or tilt)");
    if (!value.is_boolean())
      throw Error(fmt::format("?WATCH field '{}'", key), "must be true or false");
    *target = value.get<bool>();
  }
  return watch;
}

nlohmann::json parse_object(std::string_view body, std::size_t column, const char* command) {
  nlohmann::json j;
  try {
    j = parse_json_text(body);
  } catch (const JsonTextError& e) {
    throw Error(fmt::format("column {}", column + e.offset()),
                fmt::format("malformed JSON in ?{}: {}", command, e.reason()));
  }
  if (!j.is_object())
    throw Error(fmt::format("column {}", column),
                fmt::format("?{}= expects a JSON object", command));
  return j;
}

// ?RESTORE={"number":N}: N a history entry's number, from 1.
std::uint64_t parse_restore(std::string_view body, std::size_t column) {
  const nlohmann::json j = parse_object(body, column, "RESTORE");
  for (const auto& [key, value] : j.items()) {
    if (key != "number")
      throw Error(fmt::format("?RESTORE field '{}'", key), "unknown (expected number)");
  }
  const auto it = j.find("number");
  if (it == j.end())
    throw Error("?RESTORE field 'number'", "missing (the HISTORY entry to restore, from 1)");
  if (!it->is_number_unsigned() || it->get<std::uint64_t>() == 0)
    throw Error("?RESTORE field 'number'", "must be a whole number from 1 (HISTORY's number)");
  return it->get<std::uint64_t>();
}

LevelRequest parse_level(std::string_view body, std::size_t column) {
  const nlohmann::json j = parse_object(body, column, "LEVEL");
  LevelRequest level;
  bool clear = false, heading = false;
  for (const auto& [key, value] : j.items()) {
    if (key == "clear") {
      if (!value.is_boolean())
        throw Error("?LEVEL field 'clear'", "must be true or false");
      clear = value.get<bool>();
    } else if (key == "heading") {
      const auto axis =
          value.is_string() ? raised_axis_from_string(value.get<std::string>()) : std::nullopt;
      if (!axis)
        throw Error("?LEVEL field 'heading'",
                    "expected the raised end of the carrier: \"+x\", \"-x\", \"+y\" or \"-y\"");
      heading = true;
      level.raised = *axis;
    } else {
      throw Error(fmt::format("?LEVEL field '{}'", key), "unknown (expected clear or heading)");
    }
  }
  if (clear && heading)
    throw Error("?LEVEL", "clear and heading exclude each other");
  level.step = clear     ? LevelRequest::Step::kClear
               : heading ? LevelRequest::Step::kHeading
                         : LevelRequest::Step::kLevel;
  return level;
}

}  // namespace

const char* command_name(CommandKind kind) {
  for (const auto& [k, name] : kCommandNames) {
    if (k == kind)
      return name.data();
  }
  return "?";
}

bool is_control(CommandKind kind) {
  return kind == CommandKind::kCalibrate || kind == CommandKind::kFinish ||
         kind == CommandKind::kCancel || kind == CommandKind::kLevel ||
         kind == CommandKind::kRestore;
}

Command parse_command(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
    line.remove_suffix(1);
  if (line.empty() || line.front() != '?')
    throw Error("column 1", "a command starts with '?' (e.g. ?STATUS;)");
  std::size_t end = 1;
  while (end < line.size() && is_name_char(line[end]))
    ++end;
  const std::string_view name = line.substr(1, end - 1);
  Command command;
  bool known = false;
  for (const auto& [kind, n] : kCommandNames) {
    if (n == name) {
      command.kind = kind;
      known = true;
    }
  }
  if (!known)
    throw Error("column 2", fmt::format("unknown command \"{}\"", name));
  std::string_view rest = line.substr(end);
  if (!rest.empty() && rest.back() == ';')
    rest.remove_suffix(1);
  if (rest.empty()) {
    if (command.kind == CommandKind::kWatch)
      command.watch.enable = true;
    if (command.kind == CommandKind::kRestore)
      throw Error(fmt::format("column {}", end + 1),
                  R"(?RESTORE needs the entry: ?RESTORE={"number":1}; (see ?HISTORY;))");
    return command;
  }
  if (rest.front() != '=')
    throw Error(fmt::format("column {}", end + 1), "expected ';' or '=' after the command name");
  if (command.kind == CommandKind::kLevel) {
    command.level = parse_level(rest.substr(1), end + 2);
    return command;
  }
  if (command.kind == CommandKind::kRestore) {
    command.restore_number = parse_restore(rest.substr(1), end + 2);
    return command;
  }
  if (command.kind != CommandKind::kWatch)
    throw Error(fmt::format("column {}", end + 1),
                fmt::format("?{} takes no argument", command_name(command.kind)));
  command.watch = parse_watch(rest.substr(1), end + 2);
  return command;
}

int record_version_for(const Version& daemon) {
  return daemon.proto_major > 1 || (daemon.proto_major == 1 && daemon.proto_minor >= 6)
             ? kBinaryRecordV2
             : kBinaryRecordV1;
}

std::string format_command(const Command& command) {
  if (command.kind == CommandKind::kWatch)
    // "tilt" only when asked: a daemon before 1.3 refuses a field it does not know; version 1
    // records as true: one before 1.6 refuses a number.
    return fmt::format(
        R"(?WATCH={{"enable":{},"raw":{},"binary":{},"shm":{}{}}};)"
        "\n",
        command.watch.enable, command.watch.raw, record_version_text(command.watch.binary),
        record_version_text(command.watch.shm), command.watch.tilt ? R"(,"tilt":true)" : "");
  if (command.kind == CommandKind::kLevel) {
    switch (command.level.step) {
      case LevelRequest::Step::kLevel:
        return "?LEVEL;\n";
      case LevelRequest::Step::kClear:
        return "?LEVEL={\"clear\":true};\n";
      case LevelRequest::Step::kHeading:
        return fmt::format(R"(?LEVEL={{"heading":"{}"}};)"
                           "\n",
                           to_string(command.level.raised));
    }
  }
  if (command.kind == CommandKind::kRestore)
    return fmt::format(R"(?RESTORE={{"number":{}}};)"
                       "\n",
                       command.restore_number);
  return fmt::format("?{};\n", command_name(command.kind));
}

}  // namespace accelcal::protocol
