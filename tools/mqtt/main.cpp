// accelcal-mqtt: publishes one board's accelcald (status, calibration, health, events and
// decimated samples) to an MQTT broker, and serves the samples to gpsd clients (docs/mqtt.md).
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <optional>

#include "accelcal/error.hpp"
#include "bridge.hpp"
#include "bridge_config.hpp"

int main(int argc, char** argv) {
  using namespace accelcal::mqtt;
  CLI::App app{"accelcal-mqtt: accelcald to an MQTT broker and to gpsd clients"};
  std::string config_file = "/etc/accelcal/accelcal-mqtt.toml";
  bool check_only = false;
  app.add_option("-c,--config", config_file, "configuration file")->capture_default_str();
  app.add_flag("--check-config", check_only, "validate the configuration and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_default_logger(spdlog::stderr_logger_mt("accelcal-mqtt"));
  spdlog::set_pattern("%^%l%$: %v");
  // A bad configuration is permanent (exit 2: the unit's RestartPreventExitStatus= stops
  // restarting it); anything later may pass (exit 1: restarted).
  std::optional<BridgeConfig> config;
  std::optional<Credentials> credentials;
  try {
    config = load_config(config_file);
    if (!config->broker.credentials_file.empty())
      credentials = load_credentials(config->broker.credentials_file);
  } catch (const accelcal::Error& e) {
    spdlog::critical("{}", e.what());
    return 2;
  }
  if (check_only) {
    std::cout << config_file << ": ok (board " << config->topics.board_id << ", broker "
              << config->broker.host << ":" << config->broker.port << ")\n";
    return 0;
  }
  try {
    spdlog::set_level(spdlog::level::from_str(config->log_level));
    Bridge bridge(std::move(*config), std::move(credentials));
    return bridge.run();
  } catch (const accelcal::Error& e) {
    spdlog::critical("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return 1;
  }
}
