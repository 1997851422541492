// accelcal: the offline tool. Subcommands register themselves (command.hpp).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>
#include <vector>

#include "accelcal/error.hpp"
#include "command.hpp"

namespace accelcal::tool {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool register_command(Command command) {
  registry().push_back(std::move(command));
  return true;
}

}  // namespace accelcal::tool

int main(int argc, char** argv) {
  using namespace accelcal::tool;
  CLI::App app{"accelcal: field calibration of a three-axis accelerometer (MPU6050)"};
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 ok, 1 I/O or device failure, 2 bad input (names file, line, column), "
      "3 no acceptable calibration (gives the reason).");
  std::map<CLI::App*, std::function<int()>> actions;
  auto commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    actions[sub] = command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("accelcal"));
  spdlog::set_pattern("%^%l%$: %v");
  try {
    for (const auto& [sub, action] : actions) {
      if (sub->parsed())
        return action();
    }
  } catch (const accelcal::Error& e) {
    std::cerr << "accelcal: " << e.what() << '\n';
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "accelcal: internal error: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitFailure;
}
