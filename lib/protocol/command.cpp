#include "protocol/command.hpp"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/json_text.hpp"

namespace accelcal::protocol {

namespace {

constexpr std::array<std::pair<CommandKind, std::string_view>, 7> kCommandNames{{
    {CommandKind::kWatch, "WATCH"},
    {CommandKind::kPoll, "POLL"},
    {CommandKind::kStatus, "STATUS"},
    {CommandKind::kCalibrate, "CALIBRATE"},
    {CommandKind::kFinish, "FINISH"},
    {CommandKind::kCancel, "CANCEL"},
    {CommandKind::kCalibration, "CALIBRATION"},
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
    bool* target = key == "enable"   ? &watch.enable
                   : key == "raw"    ? &watch.raw
                   : key == "binary" ? &watch.binary
                   : key == "shm"    ? &watch.shm
                                     : nullptr;
    if (target == nullptr)
      throw Error(fmt::format("?WATCH field '{}'", key),
                  "unknown (expected enable, raw, binary or shm)");
    if (!value.is_boolean())
      throw Error(fmt::format("?WATCH field '{}'", key), "must be true or false");
    *target = value.get<bool>();
  }
  return watch;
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
         kind == CommandKind::kCancel;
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
    return command;
  }
  if (rest.front() != '=')
    throw Error(fmt::format("column {}", end + 1), "expected ';' or '=' after the command name");
  if (command.kind != CommandKind::kWatch)
    throw Error(fmt::format("column {}", end + 1),
                fmt::format("?{} takes no argument", command_name(command.kind)));
  command.watch = parse_watch(rest.substr(1), end + 2);
  return command;
}

std::string format_command(const Command& command) {
  if (command.kind == CommandKind::kWatch)
    return fmt::format(R"(?WATCH={{"enable":{},"raw":{},"binary":{},"shm":{}}};)"
                       "\n",
                       command.watch.enable, command.watch.raw, command.watch.binary,
                       command.watch.shm);
  return fmt::format("?{};\n", command_name(command.kind));
}

}  // namespace accelcal::protocol
