// The GPIO button, status LED and data-ready line (daemon/gpio) wired to the session and the
// sensor. make_gpio_link returns nullptr when [gpio] configures none of them.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "daemon/config.hpp"
#include "daemon/event_loop.hpp"
#include "daemon/sensor_input.hpp"
#include "daemon/session_control.hpp"

namespace accelcal::daemon {

class GpioLink {
 public:
  virtual ~GpioLink() = default;
};

// nullptr when the configuration has no [gpio] lines (or GPIO support is not built). Problems
// opening a line are reported through `report` and the daemon goes on without that line,
// unless [gpio] required = true (then accelcal::Error is thrown).
// Parses [gpio] only (for --check-config); throws accelcal::Error "file:line:col: ...".
void check_gpio_config(const Config& config);

// `level` records the carrier's level (`accelctl level`): the long press while streaming, when
// there is nothing to cancel (docs/gpio.md#the-button). A press's source is its argument.
std::unique_ptr<GpioLink> make_gpio_link(EventLoop& loop, const Config& config,
                                         SessionControl& control, SensorTrigger& sensor,
                                         std::function<void(const std::string&)> report,
                                         std::function<void(const std::string&)> level);

}  // namespace accelcal::daemon
