// The one control vocabulary of the calibration session, shared by the socket commands, the GPIO
// button and the status LED: the session's states, the actions anyone may ask for, what each
// action does in each state (control_rule, the table below), and what an indicator shows.
//
//   state       | start (?CALIBRATE;) | finish (?FINISH;) | cancel (?CANCEL;, long press) | toggle
//   (short press)
//   ------------+---------------------+-------------------+-------------------------------+---------------------
//   streaming   | start a session     | refused           | refused                       | start a
//   session calibrating | refused             | solve, then store | cancel, keep the stored one   |
//   solve, then store solving     | refused             | refused           | cancel: the solve's
//   result is | refused
//               |                     |                   | discarded, the stored one kept|
//
// Nothing is queued: an action is carried out at once or refused with the reason, and every
// request is reported on the socket (a CAL_PROGRESS "notice" naming its source, e.g.
// "button: refused: ..."), so a press is never lost silently.
//
//   control.request(kShortPress, "button");                    // a short press
//   control.add_indicator_listener([&](Indicator i) { led.show(i); });
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace accelcal::daemon {

enum class SessionState { kStreaming, kCalibrating, kSolving };
const char* to_string(SessionState s);  // "streaming", "calibrating", "solving"

enum class ControlAction {
  kStart,   // ?CALIBRATE;
  kFinish,  // ?FINISH;
  kCancel,  // ?CANCEL; and a long press
  kToggle,  // a short press: start when streaming, finish when calibrating
};
const char* to_string(ControlAction a);  // "start", "finish", "cancel", "toggle"

// The button's two gestures.
inline constexpr ControlAction kShortPress = ControlAction::kToggle;
inline constexpr ControlAction kLongPress = ControlAction::kCancel;
// While streaming there is nothing to cancel: the long press records the carrier's level
// instead (`accelctl level`, carried out by the daemon, not the session).
inline constexpr bool long_press_levels(SessionState s) {
  return s == SessionState::kStreaming;
}

// What an action does in a state: the table above.
enum class ControlEffect { kStart, kFinish, kCancel, kRefuse };
struct ControlRule {
  ControlEffect effect = ControlEffect::kRefuse;
  const char* refusal = "";  // why, when refused ("no calibration is running")
};
ControlRule control_rule(SessionState state, ControlAction action);

struct ControlOutcome {
  bool accepted = false;  // the action was carried out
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
