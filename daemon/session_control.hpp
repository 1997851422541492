// How other parts of the daemon drive and watch the calibration session without knowing its
// internals: the socket commands, the GPIO button (daemon/gpio) and the status LED use only this.
//
//   // a short press:
//   auto outcome = control.request(ControlAction::kToggle, "button");
//   // a long press:
//   control.request(ControlAction::kCancel, "button");
//   // the LED follows the indicator:
//   control.add_indicator_listener([&](Indicator i) { led.show(i); });
//
// Every request is reported on the socket (a CAL_PROGRESS "notice" naming the source), also
// when it is refused, so a press is never lost silently.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace accelcal::daemon {

enum class SessionState { kStreaming, kCalibrating, kSolving };
const char* to_string(SessionState s);  // "streaming", "calibrating", "solving"

enum class ControlAction {
  kStart,   // start a session (refused while one runs)
  kFinish,  // end the running session and solve (refused when none runs)
  kCancel,  // end it, keep the stored calibration
  kToggle,  // start when streaming, finish when calibrating; queued while solving
};
const char* to_string(ControlAction a);

struct ControlOutcome {
  bool accepted = false;  // the action was taken (or queued, see `queued`)
  bool queued = false;    // will be taken when the running solve ends
  std::string message;    // what happened, in words ("calibration started", "refused: ...")
};

// What a status LED shows: one value per pattern of the GPIO issue.
enum class Indicator {
  kStreamingCalibrated,
  kStreamingUncalibrated,
  kCalibratingWaiting,  // calibrating, the sensor is moving
  kCalibratingHolding,  // calibrating, the current pose is being held still
  kSolving,
  kSuccess,  // a result was stored (shown briefly, then back to streaming)
  kFailure,  // a result was rejected or the session was cancelled / timed out
};
const char* to_string(Indicator i);

class SessionControl {
 public:
  virtual ~SessionControl() = default;
  // `source` names who asked ("button", "socket client 3", "start-up") in reports and logs.
  virtual ControlOutcome request(ControlAction action, std::string_view source) = 0;
  virtual SessionState state() const = 0;
  // Called on the loop thread whenever the indicator changes (and once on registration).
  virtual void add_indicator_listener(std::function<void(Indicator)> listener) = 0;
};

}  // namespace accelcal::daemon
