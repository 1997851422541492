// What a button press means, given where the daemon's calibration session is:
//
//   session state | short press            | long press
//   --------------+------------------------+-------------------------------------------
//   streaming     | start a calibration    | refused: nothing to cancel
//   calibrating   | finish (solve) it      | cancel it, keep the stored calibration
//   solving       | refused: already done  | QUEUED: cancel when the solve returns, so the
//                 |                        | daemon discards that result
//
// No press is lost silently: every decision carries a message for the socket and the log.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/gpio/press_classifier.hpp"

namespace accelcal::gpio {

enum class SessionState { streaming, calibrating, solving };
enum class ButtonCommand { start_calibration, finish_calibration, cancel_calibration };
enum class Disposition { act, queued, refused };

std::string_view to_string(SessionState state);
std::string_view to_string(ButtonCommand command);
std::string_view to_string(Disposition disposition);

struct ButtonDecision {
  Press press;
  Disposition disposition = Disposition::refused;
  std::optional<ButtonCommand> command;  // set when acted on or queued
  std::string message;                   // e.g. "button: short press -> start calibration"
};

class ButtonRouter {
 public:
  ButtonDecision on_press(const Press& press, SessionState state);

  // Call when a solve returns, BEFORE using its result: a cancel queued during the solve comes
  // back here (disposition act): discard the result and keep the stored calibration.
  std::optional<ButtonDecision> on_solve_finished();

  bool cancel_queued() const { return queued_.has_value(); }
  std::uint64_t presses() const { return presses_; }
  std::uint64_t refused() const { return refused_; }

 private:
  std::optional<ButtonDecision> queued_;
  std::uint64_t presses_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace accelcal::gpio
