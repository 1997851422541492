cmake_minimum_required(VERSION 3.25)
project(accelcal VERSION 0.1.0 DESCRIPTION "Field calibration of MPU6050 accelerometers" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ACCELCAL_BUILD_TESTS "Build the unit and integration tests" ON)
option(ACCELCAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ACCELCAL_WERROR "Treat warnings as errors" ON)

include(GNUInstallDirs)
include(${CMAKE_SOURCE_DIR}/cmake/add_rooms.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)
# Optional: the daemon batches its client writes through io_uring (daemon/socket_batch.hpp).
pkg_check_modules(LIBURING IMPORTED_TARGET liburing)

# Warnings apply to our own targets only (third-party headers are included as SYSTEM).
add_library(accelcal_warnings INTERFACE)
target_compile_options(accelcal_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wimplicit-fallthrough)
if(ACCELCAL_WERROR)
  target_compile_options(accelcal_warnings INTERFACE -Werror)
endif()

# Where the optional shared reference data (../shared/data) lives; tests skip without it.
set(ACCELCAL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding reference recordings (xsens/); tests skip where it is absent")

add_subdirectory(lib)
add_subdirectory(daemon)
add_subdirectory(tools)
# Units, sysusers/tmpfiles entries and packaging (engineer-owned files; optional until they land).
if(EXISTS ${CMAKE_SOURCE_DIR}/systemd/CMakeLists.txt)
  add_subdirectory(systemd)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/config/CMakeLists.txt)
  add_subdirectory(config)
endif()

if(ACCELCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ACCELCAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(EXISTS ${CMAKE_SOURCE_DIR}/cmake/packaging.cmake)
  include(${CMAKE_SOURCE_DIR}/cmake/packaging.cmake)
endif()

install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
