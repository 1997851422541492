#include "daemon/session_control.hpp"

namespace accelcal::daemon {

const char* to_string(SessionState s) {
  switch (s) {
    case SessionState::kStreaming:
      return "streaming";
    case SessionState::kCalibrating:
      return "calibrating";
    case SessionState::kSolving:
      return "solving";
  }
  return "?";
}

const char* to_string(ControlAction a) {
  switch (a) {
    case ControlAction::kStart:
      return "start";
    case ControlAction::kFinish:
      return "finish";
    case ControlAction::kCancel:
      return "cancel";
    case ControlAction::kToggle:
      return "toggle";
  }
  return "?";
}

const char* to_string(Indicator i) {
  switch (i) {
    case Indicator::kStreamingCalibrated:
      return "streaming-calibrated";
    case Indicator::kStreamingUncalibrated:
      return "streaming-uncalibrated";
    case Indicator::kCalibratingWaiting:
      return "calibrating-waiting";
    case Indicator::kCalibratingHolding:
      return "calibrating-holding";
    case Indicator::kSolving:
      return "solving";
    case Indicator::kSuccess:
      return "success";
    case Indicator::kFailure:
      return "failure";
  }
  return "?";
}

ControlRule control_rule(SessionState state, ControlAction action) {
  using A = ControlAction;
  using E = ControlEffect;
  switch (state) {
    case SessionState::kStreaming:
      if (action == A::kStart || action == A::kToggle)
        return {E::kStart, ""};
      return {E::kRefuse, action == A::kCancel ? "no calibration is running, nothing to cancel"
                                               : "no calibration is running"};
    case SessionState::kCalibrating:
      if (action == A::kFinish || action == A::kToggle)
        return {E::kFinish, ""};
      if (action == A::kCancel)
        return {E::kCancel, ""};
      return {E::kRefuse, "a calibration is already running (finish or cancel it first)"};
    case SessionState::kSolving:
      // The operator's part is done; only a cancel (to keep the stored calibration) still
      // changes anything. A start or a second finish would lose or repeat the result.
      if (action == A::kCancel)
        return {E::kCancel, ""};
      return {E::kRefuse, "the calibration is being solved; its result comes in a moment"};
  }
  return {E::kRefuse, "unknown state"};
}

}  // namespace accelcal::daemon
