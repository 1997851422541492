// Commands clients send, gpsd style: `?NAME;` or `?NAME={json};`, one per line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "accelcal/alignment.hpp"
#include "protocol/messages.hpp"

namespace accelcal::protocol {

enum class CommandKind {
  kWatch,        // ?WATCH={"enable":true,"raw":false,"binary":false,"shm":false};
  kPoll,         // ?POLL;         the latest sample
  kStatus,       // ?STATUS;
  kCalibrate,    // ?CALIBRATE;    start a session (privileged)
  kFinish,       // ?FINISH;       end it and solve (privileged)
  kCancel,       // ?CANCEL;       end it, keep the stored calibration (privileged)
  kCalibration,  // ?CALIBRATION;  the stored calibration
  kLevel,        // ?LEVEL;        record the carrier's frame (privileged; LevelRequest)
  kHistory,      // ?HISTORY;      the calibrations the stored one replaced
  kRestore,      // ?RESTORE={"number":N};  make history entry N the one in use (privileged)
};

// ?LEVEL; records the carrier resting level (roll, pitch; yaw back to 0);
// ?LEVEL={"heading":"+x"}; the yaw, from the carrier tilted with its +x end raised;
// ?LEVEL={"clear":true}; removes the alignment.
struct LevelRequest {
  enum class Step { kLevel, kHeading, kClear };
  Step step = Step::kLevel;
  RaisedAxis raised = RaisedAxis::kPlusX;  // for kHeading
};

struct Command {
  CommandKind kind = CommandKind::kStatus;
  Watch watch;         // only for kWatch; fields missing in the request keep these defaults
  LevelRequest level;  // only for kLevel
  std::uint64_t restore_number = 0;  // only for kRestore: HISTORY's `number`, from 1
};

// A command without arguments (the others keep their defaults).
inline Command command_of(CommandKind kind) {
  Command command;
  command.kind = kind;
  return command;
}

const char* command_name(CommandKind kind);  // "WATCH", ...
// Whether the command changes the calibration (and so needs a privileged peer).
bool is_control(CommandKind kind);

// Parses one line without its '\n'. Throws accelcal::Error with the column and what is wrong.
Command parse_command(std::string_view line);

// The command as the line a client sends, ending in '\n'.
std::string format_command(const Command& command);

// The binary record version a client asks a daemon for (?WATCH "binary" or "shm"): 2 (ACS2,
// with the gyro) from protocol 1.6 on, else 1 (a daemon before 1.6 refuses a number there).
int record_version_for(const Version& daemon);

}  // namespace accelcal::protocol
