// The one interface over libgpiod's character-device API. Two small adapters implement it:
// backend_gpiod1.cpp (libgpiod 1.6, Debian 12 / Raspberry Pi OS 12) and backend_gpiod2.cpp
// (libgpiod 2.x, Debian 13 / Raspberry Pi OS 13); CMake compiles the one matching pkg-config's
// libgpiod version. Nothing here uses sysfs.
//
// Set-up calls throw accelcal::SystemError with the chip path and line named (errnum() keeps
// errno: ENOENT, EBUSY, EACCES); the event and value calls are noexcept and return -errno.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "daemon/gpio/debouncer.hpp"
#include "daemon/gpio/gpio_config.hpp"

namespace accelcal::gpio {

struct ChipInfo {
  std::string path;   // /dev/gpiochip0
  std::string name;   // gpiochip0
  std::string label;  // pinctrl-bcm2711, gpio-sim.0-node0
  unsigned num_lines = 0;
};

struct LineInfo {
  unsigned offset = 0;
  std::string name;  // empty when the line has none
  bool used = false;
  std::string consumer;  // who holds it, when used
};

struct InputSettings {
  Bias bias = Bias::as_is;
  bool active_low = false;
  Edge edge = Edge::both;
  std::chrono::microseconds debounce{0};  // kernel debounce to ask for (libgpiod 2 only)
  std::string consumer;
};

// A requested input line with edge events. Move-only.
class InputRequest {
 public:
  struct Impl;
  explicit InputRequest(std::unique_ptr<Impl> impl);
  InputRequest(InputRequest&&) noexcept;
  InputRequest& operator=(InputRequest&&) noexcept;
  ~InputRequest();

  int fd() const;  // non-blocking; readable when edge events are queued
  // Reads queued edges (logical level after active-low, CLOCK_MONOTONIC kernel timestamps).
  // Returns how many were stored, 0 when none are queued, or -errno.
  int read_edges(std::span<LevelChange> out) noexcept;
  // The line's logical level now, or -errno.
  int value() noexcept;
  // The debounce period the kernel applies (0: none; then debounce in software).
  std::chrono::microseconds kernel_debounce() const;
  // Edges the kernel dropped because its queue overflowed (libgpiod 2's sequence numbers;
  // always 0 with libgpiod 1).
  std::uint64_t lost_edges() const;

 private:
  std::unique_ptr<Impl> impl_;
};

// A requested output line. Move-only.
class OutputRequest {
 public:
  struct Impl;
  explicit OutputRequest(std::unique_ptr<Impl> impl);
  OutputRequest(OutputRequest&&) noexcept;
  OutputRequest& operator=(OutputRequest&&) noexcept;
  ~OutputRequest();

  // Sets the logical level (active = lit for an LED); 0 or -errno.
  int set(bool active) noexcept;

 private:
  std::unique_ptr<Impl> impl_;
};

// An open chip. Move-only.
class Chip {
 public:
  struct Impl;
  // Throws SystemError (errnum ENOENT, EACCES, ...) naming `path`.
  explicit Chip(const std::string& path);
  Chip(Chip&&) noexcept;
  Chip& operator=(Chip&&) noexcept;
  ~Chip();

  ChipInfo info() const;
  LineInfo line_info(unsigned offset) const;  // throws SystemError
  std::optional<unsigned> find_line(std::string_view name) const;
  // Throw SystemError (EBUSY when another consumer holds the line).
  InputRequest request_input(unsigned offset, const InputSettings& settings);
  OutputRequest request_output(unsigned offset, bool active_low, bool initial_active,
                               const std::string& consumer);

 private:
  std::unique_ptr<Impl> impl_;
};

// "libgpiod 1.6.3" / "libgpiod 2.1.3" and its major version (1 or 2).
std::string libgpiod_version();
int libgpiod_generation();
bool is_gpiochip_device(const std::string& path);

}  // namespace accelcal::gpio
