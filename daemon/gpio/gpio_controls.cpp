#include "daemon/gpio/gpio_controls.hpp"

#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <time.h>

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <limits>

#include "accelcal/error.hpp"
#include "daemon/gpio/line_open.hpp"

namespace accelcal::gpio {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string ms(std::chrono::nanoseconds d) {
  return fmt::format("{} ms", std::chrono::duration_cast<std::chrono::milliseconds>(d).count());
}

}  // namespace

GpioControls::GpioControls(const GpioConfig& config, PressHandler on_press)
    : on_press_(std::move(on_press)),
      epoll_(::epoll_create1(EPOLL_CLOEXEC)),
      timer_(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC)) {
  if (!epoll_)
    throw SystemError("gpio", "epoll_create1", errno);
  if (!timer_)
    throw SystemError("gpio", "timerfd_create", errno);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = timer_.get();
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, timer_.get(), &ev) < 0)
    throw SystemError("gpio", "epoll_ctl(timerfd)", errno);

  // Each control is optional: without `required`, a failure leaves it off and is reported.
  auto attempt = [&](auto&& open, const std::string& what) {
    try {
      open();
    } catch (const Error& e) {
      if (config.required)
        throw;
      problems_.push_back(
          fmt::format("GPIO {} disabled ([gpio] required = false): {}", what, e.what()));
    }
  };
  if (config.button)
    attempt([&] { open_button(*config.button, config.consumer); }, "button");
  if (config.led)
    attempt([&] { open_led(*config.led, config.consumer); }, "status LED");
  rearm();
}

GpioControls::~GpioControls() {
  if (led_)
    led_->set(false);
}

void GpioControls::open_button(const ButtonConfig& config, const std::string& consumer) {
  InputSettings settings;
  settings.bias = config.bias;
  settings.active_low = config.active_low;
  settings.edge = Edge::both;  // the press edge and the release, to time the press
  settings.consumer = consumer;
  if (config.debounce_mode != DebounceMode::software)
    settings.debounce = config.debounce;
  OpenedInput opened = open_input(config.address, settings);

  const auto kernel = opened.request.kernel_debounce();
  std::chrono::nanoseconds software{0};
  std::string debounce;
  if (config.debounce_mode == DebounceMode::kernel && kernel.count() == 0 &&
      config.debounce.count() > 0)
    throw Error(config.address.where,
                fmt::format("debounce = \"kernel\" but {} with this chip offers no kernel "
                            "debounce; use \"auto\" or \"software\"",
                            libgpiod_version()));
  if (kernel.count() > 0) {
    debounce = "kernel debounce " + ms(kernel);
  } else {
    software = config.debounce;
    debounce = "software debounce " + ms(software);
  }
  const int level = opened.request.value();
  logic_.emplace(software, config.long_press, level == 1);

  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = opened.request.fd();
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, opened.request.fd(), &ev) < 0)
    throw SystemError(config.address.where, "epoll_ctl(button line)", errno);
  button_description_ = fmt::format("{}, {}, {}, {}, long press {}", opened.description,
                                    config.active_low ? "active-low" : "active-high",
                                    to_string(config.bias), debounce, ms(config.long_press));
  button_.emplace(std::move(opened.request));
}

void GpioControls::open_led(const LedConfig& config, const std::string& consumer) {
  OpenedOutput opened = open_output(config.address, config.active_low, false, consumer);
  led_description_ =
      fmt::format("{}, {}", opened.description, config.active_low ? "active-low" : "active-high");
  led_.emplace(std::move(opened.request));
  led_written_ = false;
  drive_led();
}

void GpioControls::dispatch() {
  std::uint64_t expirations = 0;
  while (::read(timer_.get(), &expirations, sizeof expirations) > 0) {
  }
  if (button_) {
    std::array<LevelChange, 16> edges{};
    for (;;) {
      const int n = button_->read_edges(edges);
      if (n < 0) {
        ++counters_.read_errors;
        break;
      }
      if (n == 0)
        break;
      counters_.edges += static_cast<std::uint64_t>(n);
      for (int i = 0; i < n; ++i)
        deliver(logic_->on_edge(edges[static_cast<std::size_t>(i)]));
      if (static_cast<std::size_t>(n) < edges.size())
        break;
    }
  }
  const std::int64_t now = monotonic_ns();
  if (logic_)
    deliver(logic_->poll(now));
  if (sequencer_.poll(now))
    drive_led();
  rearm();
}

void GpioControls::deliver(const std::vector<Press>& presses) {
  for (const Press& p : presses)
    if (on_press_)
      on_press_(p);
}

void GpioControls::show(LedPattern pattern) {
  sequencer_.show(pattern, monotonic_ns());
  drive_led();
  rearm();
}

void GpioControls::drive_led() {
  if (!led_)
    return;
  const bool lit = sequencer_.lit();
  if (led_written_ && lit == led_state_)
    return;
  if (led_->set(lit) < 0) {
    ++counters_.led_errors;
    return;
  }
  led_written_ = true;
  led_state_ = lit;
}

void GpioControls::rearm() {
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  std::int64_t next = kNever;
  if (led_)  // nothing to blink without an LED: do not wake up for it
    next = sequencer_.deadline_ns().value_or(kNever);
  if (logic_)
    next = std::min(next, logic_->deadline_ns().value_or(kNever));
  itimerspec spec{};
  if (next != kNever) {
    // An absolute deadline already past fires at once; 0 would disarm, so use 1 ns.
    const std::int64_t at = std::max<std::int64_t>(next, 1);
    spec.it_value.tv_sec = at / 1'000'000'000;
    spec.it_value.tv_nsec = at % 1'000'000'000;
  }
  ::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr);
}

GpioControls::Counters GpioControls::counters() const {
  Counters c = counters_;
  if (logic_)
    c.bounces_suppressed = logic_->bounces_suppressed();
  if (button_)
    c.lost_edges = button_->lost_edges();
  return c;
}

}  // namespace accelcal::gpio
