# accelcal_gpio: the calibration button, status LED and data-ready line over libgpiod's
# character-device API. One interface (chip_backend.hpp), two adapters: the one matching
# pkg-config's libgpiod version is compiled (1.x: backend_gpiod1.cpp, 2.x: backend_gpiod2.cpp).
# Point PKG_CONFIG_PATH at another libgpiod's .pc to build against it (tools/ci/gpiod2.sh);
# the top-level CMakeLists.txt finds it (PkgConfig::GPIOD).
string(REGEX MATCH "^[0-9]+" _gpiod_major "${GPIOD_VERSION}")
if(_gpiod_major GREATER_EQUAL 2)
  set(_gpiod_adapter backend_gpiod2.cpp)
else()
  set(_gpiod_adapter backend_gpiod1.cpp)
endif()
set(ACCELCAL_GPIOD_API "${_gpiod_major}" CACHE STRING "libgpiod generation the GPIO adapter uses (from pkg-config)" FORCE)
message(STATUS "accelcal_gpio: libgpiod ${GPIOD_VERSION} (${GPIOD_INCLUDE_DIRS}) -> ${_gpiod_adapter}")

# The pure logic (no libgpiod): unit-tested on synthetic timings.
add_library(accelcal_gpio_logic STATIC debouncer.cpp press_classifier.cpp button_logic.cpp
            led_pattern.cpp gpio_config.cpp)
target_include_directories(accelcal_gpio_logic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(accelcal_gpio_logic PUBLIC accelcal::core PkgConfig::TOMLPP fmt::fmt
                      PRIVATE accelcal_warnings)

add_library(accelcal_gpio STATIC ${_gpiod_adapter} line_open.cpp gpio_controls.cpp data_ready.cpp)
add_library(accelcal::gpio ALIAS accelcal_gpio)
target_link_libraries(accelcal_gpio PUBLIC accelcal_gpio_logic PRIVATE PkgConfig::GPIOD
                      accelcal_warnings)

# gpio-probe: lists chips and lines, and watches the button as the daemon would (docs/gpio.md).
add_executable(accelcal-gpio-probe gpio_probe.cpp)
target_link_libraries(accelcal-gpio-probe PRIVATE accelcal_gpio accelcald_control CLI11::CLI11
                      accelcal_warnings)
install(TARGETS accelcal-gpio-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
