#include "daemon/gpio/data_ready.hpp"

#include <fmt/format.h>

#include <array>

#include "daemon/gpio/line_open.hpp"

namespace accelcal::gpio {

DataReadyLine DataReadyLine::open(const DataReadyConfig& config, const std::string& consumer) {
  InputSettings settings;
  settings.bias = config.bias;
  settings.active_low = false;
  settings.edge = config.edge;
  settings.consumer = consumer + " data-ready";
  OpenedInput opened = open_input(config.address, settings);
  return DataReadyLine(std::move(opened.request),
                       fmt::format("{}, {} edge", opened.description, to_string(config.edge)));
}

std::size_t DataReadyLine::read(std::span<std::int64_t> timestamps_ns) noexcept {
  std::array<LevelChange, 16> edges{};
  std::size_t stored = 0;
  while (stored < timestamps_ns.size()) {
    const std::size_t want = std::min(edges.size(), timestamps_ns.size() - stored);
    const int n = request_.read_edges(std::span(edges.data(), want));
    if (n < 0) {
      ++read_errors_;
      break;
    }
    for (int i = 0; i < n; ++i)
      timestamps_ns[stored++] = edges[static_cast<std::size_t>(i)].t_ns;
    edges_ += static_cast<std::uint64_t>(n);
    if (static_cast<std::size_t>(n) < want)
      break;
  }
  return stored;
}

}  // namespace accelcal::gpio
