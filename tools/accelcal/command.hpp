// Each `accelcal` subcommand lives in its own cmd_*.cpp and registers itself here, so adding a
// subcommand never touches main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace accelcal::tool {

// Exit codes shared by all subcommands (documented in README and `accelcal --help`).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // I/O or device failure
inline constexpr int kExitBadInput = 2;  // malformed input: message names file, line, column
inline constexpr int kExitRejected = 3;  // no acceptable calibration: message gives the reason

struct Command {
  std::string name;
  std::string description;
  // Adds the subcommand's options to `sub` and returns the action run when it is chosen.
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

// Called from a static initialiser in each cmd_*.cpp; returns true.
bool register_command(Command command);

}  // namespace accelcal::tool
