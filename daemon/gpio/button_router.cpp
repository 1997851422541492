#include "daemon/gpio/button_router.hpp"

#include <fmt/format.h>

namespace accelcal::gpio {

std::string_view to_string(SessionState state) {
  switch (state) {
    case SessionState::streaming:
      return "streaming";
    case SessionState::calibrating:
      return "calibrating";
    case SessionState::solving:
      return "solving";
  }
  return "?";
}

std::string_view to_string(ButtonCommand command) {
  switch (command) {
    case ButtonCommand::start_calibration:
      return "start calibration";
    case ButtonCommand::finish_calibration:
      return "finish calibration";
    case ButtonCommand::cancel_calibration:
      return "cancel calibration";
  }
  return "?";
}

std::string_view to_string(Disposition disposition) {
  switch (disposition) {
    case Disposition::act:
      return "act";
    case Disposition::queued:
      return "queued";
    case Disposition::refused:
      return "refused";
  }
  return "?";
}

namespace {

ButtonDecision act(const Press& press, ButtonCommand command) {
  return {press, Disposition::act, command,
          fmt::format("button: {} -> {}", to_string(press.kind), to_string(command))};
}

ButtonDecision refuse(const Press& press, std::string_view why) {
  return {press, Disposition::refused, std::nullopt,
          fmt::format("button: {} ignored: {}", to_string(press.kind), why)};
}

}  // namespace

ButtonDecision ButtonRouter::on_press(const Press& press, SessionState state) {
  ++presses_;
  const bool is_long = press.kind == PressKind::long_press;
  ButtonDecision decision;
  switch (state) {
    case SessionState::streaming:
      decision = is_long ? refuse(press, "no calibration is running, nothing to cancel")
                         : act(press, ButtonCommand::start_calibration);
      break;
    case SessionState::calibrating:
      decision = act(
          press, is_long ? ButtonCommand::cancel_calibration : ButtonCommand::finish_calibration);
      break;
    case SessionState::solving:
      if (is_long) {
        decision = {press, Disposition::queued, ButtonCommand::cancel_calibration,
                    "button: long press during solving: cancel queued, the result will be "
                    "discarded and the stored calibration kept"};
        queued_ = decision;
      } else {
        decision = refuse(press, "the calibration is being solved; wait for its result");
      }
      break;
  }
  if (decision.disposition == Disposition::refused)
    ++refused_;
  return decision;
}

std::optional<ButtonDecision> ButtonRouter::on_solve_finished() {
  if (!queued_)
    return std::nullopt;
  ButtonDecision decision = *queued_;
  queued_.reset();
  decision.disposition = Disposition::act;
  decision.message = "button: queued long press -> cancel calibration (solve result discarded)";
  return decision;
}

}  // namespace accelcal::gpio
