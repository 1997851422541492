// The sensor's data-ready output (MPU6050 INT pin) on a GPIO line: each edge wakes the daemon
// instead of a timer, and the kernel's edge timestamp (CLOCK_MONOTONIC, taken in the interrupt)
// becomes the sample's time, free of the loop's wake-up jitter.
//
// Integration (daemon):
//   if (cfg.data_ready) {
//     auto drdy = accelcal::gpio::DataReadyLine::open(*cfg.data_ready, cfg.consumer);
//     loop.add_fd(drdy.fd(), EPOLLIN, [&](uint32_t) {
//       std::array<std::int64_t, 16> t;
//       std::size_t n = drdy.read(t);           // noexcept; 0 on a spurious wake-up
//       for (std::size_t i = 0; i < n; ++i) read_sample_stamped(t[i]);
//     });
//   }
// Enable the sensor's data-ready interrupt yourself (INT_ENABLE.DATA_RDY_EN, INT_PIN_CFG).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "daemon/gpio/chip_backend.hpp"
#include "daemon/gpio/gpio_config.hpp"

namespace accelcal::gpio {

class DataReadyLine {
 public:
  // Throws accelcal::Error with the messages of line_open.hpp (missing, busy, permission).
  static DataReadyLine open(const DataReadyConfig& config, const std::string& consumer);

  int fd() const { return request_.fd(); }
  // Timestamps (ns, CLOCK_MONOTONIC) of the edges queued since the last call, oldest first.
  // Real-time path: no throw, no logging; failures are counted.
  std::size_t read(std::span<std::int64_t> timestamps_ns) noexcept;

  const std::string& description() const { return description_; }
  std::uint64_t edges() const { return edges_; }
  std::uint64_t read_errors() const { return read_errors_; }
  std::uint64_t lost_edges() const { return request_.lost_edges(); }

 private:
  DataReadyLine(InputRequest request, std::string description)
      : request_(std::move(request)), description_(std::move(description)) {}

  InputRequest request_;
  std::string description_;
  std::uint64_t edges_ = 0;
  std::uint64_t read_errors_ = 0;
};

}  // namespace accelcal::gpio
