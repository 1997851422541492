// accelcald: reads the accelerometer, calibrates it on request and serves corrected samples on
// a Unix socket. Options override the configuration file; --check-config only validates.
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <exception>
#include <filesystem>
#include <iostream>

#include "accelcal/error.hpp"
#include "daemon/config.hpp"
#include "daemon/daemon.hpp"
#include "daemon/gpio_link.hpp"

namespace {
constexpr const char* kDefaultConfig = "/etc/accelcal/accelcald.toml";
// Exit statuses the unit does not restart (RestartPreventExitStatus=2 3): restarting cannot
// fix a bad configuration, nor a device the service may not open (EPERM from the device
// policy, EACCES from file permissions); the log says which and what to change.
constexpr int kExitBadConfig = 2;
constexpr int kExitDeviceRefused = 3;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"accelcald: calibrates an MPU6050 accelerometer and serves corrected samples"};
  std::string config_path;
  bool check_config = false;
  std::vector<std::string> overrides;
  std::string socket_path, sensor_kind, state_directory, log_level;
  app.add_option("-c,--config", config_path,
                 std::string("configuration file (default ") + kDefaultConfig +
                     " if it exists, else built-in defaults)");
  app.add_flag("--check-config", check_config,
               "validate the configuration (file and overrides), print the result and exit");
  app.add_option("-s,--socket", socket_path, "[socket] path");
  app.add_option("--sensor", sensor_kind, "[sensor] kind: mpu6050 or sim");
  app.add_option("--state-directory", state_directory, "[calibration] state_directory");
  app.add_option("--log-level", log_level, "[logging] level: trace debug info warn error");
  app.add_option("-o,--set", overrides,
                 "override any key: section.key=value (TOML value; bare words are strings)");
  app.set_version_flag("--version", ACCELCAL_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadConfig;
  }
  // The named options are shorthands of overrides, applied after the -o ones.
  auto quoted = [](const std::string& s) {
    std::string q = "\"";
    for (const char c : s) {
      if (c == '"' || c == '\\')
        q += '\\';
      q += c;
    }
    return q + "\"";
  };
  if (!socket_path.empty())
    overrides.push_back("socket.path=" + quoted(socket_path));
  if (!sensor_kind.empty())
    overrides.push_back("sensor.kind=" + quoted(sensor_kind));
  if (!state_directory.empty())
    overrides.push_back("calibration.state_directory=" + quoted(state_directory));
  if (!log_level.empty())
    overrides.push_back("logging.level=" + quoted(log_level));
  if (config_path.empty() && std::filesystem::exists(kDefaultConfig))
    config_path = kDefaultConfig;

  spdlog::set_default_logger(spdlog::stderr_logger_mt("accelcald"));
  spdlog::set_pattern("%^%l%$: %v");
  accelcal::daemon::Config config;
  try {
    config = accelcal::daemon::load_config(config_path, overrides);
    accelcal::daemon::check_gpio_config(config);
  } catch (const accelcal::Error& e) {
    std::cerr << "accelcald: bad configuration: " << e.what() << '\n';
    return kExitBadConfig;
  }
  if (check_config) {
    std::cout << "accelcald: configuration OK ("
              << (config_path.empty() ? std::string("built-in defaults") : config_path)
              << "): sensor " << config.sensor.kind << ", socket " << config.socket.path
              << ", state directory " << config.calibration.state_directory << '\n';
    return 0;
  }
  spdlog::set_level(spdlog::level::from_str(config.logging.level));
  try {
    accelcal::daemon::Daemon daemon(std::move(config), {config_path, overrides});
    return daemon.run();
  } catch (const accelcal::SystemError& e) {
    spdlog::critical("{}", e.what());
    return e.errnum() == EPERM || e.errnum() == EACCES ? kExitDeviceRefused : 1;
  } catch (const accelcal::Error& e) {
    spdlog::critical("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return 1;
  }
}
