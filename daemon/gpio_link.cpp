#include "daemon/gpio_link.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <optional>

#include "accelcal/error.hpp"
#include "daemon/gpio/data_ready.hpp"
#include "daemon/gpio/gpio_config.hpp"
#include "daemon/gpio/gpio_controls.hpp"
#include "daemon/gpio/press_classifier.hpp"

namespace accelcal::daemon {

namespace {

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

class GpioLinkImpl final : public GpioLink {
 public:
  GpioLinkImpl(EventLoop& loop, const gpio::GpioConfig& config, SessionControl& control,
               SensorTrigger& sensor, std::function<void(const std::string&)> report,
               std::function<void(const std::string&)> level)
      : loop_(loop),
        control_(control),
        sensor_(sensor),
        report_(std::move(report)),
        level_(std::move(level)) {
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
  // The press is an action of the shared vocabulary (session_control.hpp); the session decides,
  // carries it out and reports it on the socket and in the log, as for a socket command.
  // A long press while streaming has nothing to cancel: it records the carrier's level.
  void on_press(const gpio::Press& press) {
    const bool is_long = press.kind == gpio::PressKind::long_press;
    if (is_long && long_press_levels(control_.state()) && level_) {
      level_("button (long press)");
      return;
    }
    control_.request(is_long ? kLongPress : kShortPress,
                     is_long ? "button (long press)" : "button (short press)");
  }

  EventLoop& loop_;
  SessionControl& control_;
  SensorTrigger& sensor_;
  std::function<void(const std::string&)> report_;
  std::function<void(const std::string&)> level_;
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
                                         std::function<void(const std::string&)> report,
                                         std::function<void(const std::string&)> level) {
  if (!config.gpio)
    return nullptr;
  const gpio::GpioConfig gpio_config = gpio::parse_gpio_config(config.gpio.get(), config.source);
  if (!gpio_config.button && !gpio_config.led && !gpio_config.data_ready)
    return nullptr;
  return std::make_unique<GpioLinkImpl>(loop, gpio_config, control, sensor, std::move(report),
                                        std::move(level));
}

}  // namespace accelcal::daemon
