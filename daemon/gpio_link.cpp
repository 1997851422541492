#include "daemon/gpio_link.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <optional>

#include "accelcal/error.hpp"
#include "daemon/gpio/button_router.hpp"
#include "daemon/gpio/data_ready.hpp"
#include "daemon/gpio/gpio_config.hpp"
#include "daemon/gpio/gpio_controls.hpp"

namespace accelcal::daemon {

namespace {

gpio::SessionState to_gpio(SessionState s) {
  switch (s) {
    case SessionState::kStreaming:
      return gpio::SessionState::streaming;
    case SessionState::kCalibrating:
      return gpio::SessionState::calibrating;
    case SessionState::kSolving:
      return gpio::SessionState::solving;
  }
  return gpio::SessionState::streaming;
}

gpio::LedPattern to_pattern(Indicator i) {
  switch (i) {
    case Indicator::kStreamingCalibrated:
      return gpio::LedPattern::streaming_calibrated;
    case Indicator::kStreamingUncalibrated:
      return gpio::LedPattern::streaming_uncalibrated;
    case Indicator::kCalibratingWaiting:
      return gpio::LedPattern::calibrating;
    case Indicator::kCalibratingHolding:
      return gpio::LedPattern::holding_still;
    case Indicator::kSolving:
      return gpio::LedPattern::solving;
    case Indicator::kSuccess:
      return gpio::LedPattern::success;
    case Indicator::kFailure:
      return gpio::LedPattern::failure;
  }
  return gpio::LedPattern::off;
}

ControlAction to_action(gpio::ButtonCommand c) {
  switch (c) {
    case gpio::ButtonCommand::start_calibration:
      return ControlAction::kStart;
    case gpio::ButtonCommand::finish_calibration:
      return ControlAction::kFinish;
    case gpio::ButtonCommand::cancel_calibration:
      return ControlAction::kCancel;
  }
  return ControlAction::kCancel;
}

class GpioLinkImpl final : public GpioLink {
 public:
  GpioLinkImpl(EventLoop& loop, const gpio::GpioConfig& config, SessionControl& control,
               SensorTrigger& sensor, std::function<void(const std::string&)> report)
      : loop_(loop), control_(control), sensor_(sensor), report_(std::move(report)) {
    controls_.emplace(config, [this](const gpio::Press& press) { on_press(press); });
    for (const auto& problem : controls_->problems())
      report_("gpio: " + problem);
    loop_.add_fd(controls_->fd(), EPOLLIN, [this](std::uint32_t) { controls_->dispatch(); });
    control_.add_indicator_listener([this](Indicator i) { controls_->show(to_pattern(i)); });
    if (config.data_ready) {
      try {
        data_ready_.emplace(gpio::DataReadyLine::open(*config.data_ready, config.consumer));
        loop_.add_fd(data_ready_->fd(), EPOLLIN, [this](std::uint32_t) {
          std::array<std::int64_t, 16> t{};
          const std::size_t n = data_ready_->read(t);
          for (std::size_t i = 0; i < n; ++i)
            sensor_.data_ready(t[i]);
        });
        sensor_.use_external_trigger(true);
      } catch (const Error& e) {
        if (config.required)
          throw;
        report_(std::string("gpio: data-ready line off: ") + e.what());
      }
    }
  }
  ~GpioLinkImpl() override {
    if (data_ready_) {
      sensor_.use_external_trigger(false);
      loop_.remove_fd(data_ready_->fd());
    }
    loop_.remove_fd(controls_->fd());
  }

 private:
  void on_press(const gpio::Press& press) {
    const gpio::ButtonDecision d = router_.on_press(press, to_gpio(control_.state()));
    report_(d.message);
    // The session can cancel while solving (it discards the solve's result), so a queued
    // cancel is carried out at once: the effect the router's queue describes.
    if (d.command && d.disposition != gpio::Disposition::refused)
      control_.request(to_action(*d.command), "button");
  }

  EventLoop& loop_;
  SessionControl& control_;
  SensorTrigger& sensor_;
  std::function<void(const std::string&)> report_;
  gpio::ButtonRouter router_;
  std::optional<gpio::GpioControls> controls_;
  std::optional<gpio::DataReadyLine> data_ready_;
};

}  // namespace

void check_gpio_config(const Config& config) {
  if (config.gpio)
    (void)gpio::parse_gpio_config(config.gpio.get(), config.source);
}

std::unique_ptr<GpioLink> make_gpio_link(EventLoop& loop, const Config& config,
                                         SessionControl& control, SensorTrigger& sensor,
                                         std::function<void(const std::string&)> report) {
  if (!config.gpio)
    return nullptr;
  const gpio::GpioConfig gpio_config = gpio::parse_gpio_config(config.gpio.get(), config.source);
  if (!gpio_config.button && !gpio_config.led && !gpio_config.data_ready)
    return nullptr;
  return std::make_unique<GpioLinkImpl>(loop, gpio_config, control, sensor, std::move(report));
}

}  // namespace accelcal::daemon
