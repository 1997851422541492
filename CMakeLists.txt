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
# Warnings are errors for developers and in CI (tools/test.sh and tools/ci/*.sh turn it on, as
# does the "dev" preset), never in a user's build: a newer compiler's new warning must not stop
# someone from building a release.
option(ACCELCAL_WERROR "Treat warnings as errors (developers and CI)" OFF)
# The daemon batches its client writes through io_uring (daemon/socket_batch.hpp) and falls back
# to sendmsg at run time; OFF builds the sendmsg path only (no liburing needed).
option(ACCELCAL_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; tools/ci/fuzz.sh)" OFF)
option(ACCELCAL_WITH_IO_URING "Batch the daemon's client writes with io_uring (liburing)" ON)

include(GNUInstallDirs)
# The installed headers' own root (cmake/export.cmake): include/accelcal/{accelcal,protocol}/.
set(ACCELCAL_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/accelcal)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# accelcal-mqtt (tools/mqtt): the MQTT client library.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
if(ACCELCAL_WITH_IO_URING)
  pkg_check_modules(LIBURING REQUIRED IMPORTED_TARGET liburing)
endif()

# Warnings apply to our own targets only (third-party headers are included as SYSTEM).
add_library(accelcal_warnings INTERFACE)
target_compile_options(accelcal_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wimplicit-fallthrough)
if(ACCELCAL_WERROR)
  target_compile_options(accelcal_warnings INTERFACE -Werror)
endif()

# Sanitizer build (tools/ci/sanitizers.sh): e.g. address,undefined. Every target is instrumented
# (at -O1, frames kept) except those with the property ACCELCAL_UNINSTRUMENTED (lib/calib: the
# Ceres solver, the slowest code to compile, twice as slow again under ASan), built with the
# plain build's flags plus the instrumented code's choice of Eigen allocator (below).
set(ACCELCAL_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=...); empty: none")
if(ACCELCAL_SANITIZE)
  set(_accelcal_instrumented "$<NOT:$<BOOL:$<TARGET_PROPERTY:ACCELCAL_UNINSTRUMENTED>>>")
  add_compile_options("$<${_accelcal_instrumented}:-fsanitize=${ACCELCAL_SANITIZE}>"
                      "$<${_accelcal_instrumented}:-fno-sanitize-recover=undefined>"
                      "$<${_accelcal_instrumented}:-fno-omit-frame-pointer>"
                      "$<${_accelcal_instrumented}:-O1>")
  # Eigen allocates through its own aligned malloc (the offset stored before the block) when
  # __SANITIZE_ADDRESS__ is defined and through plain malloc otherwise: an uninstrumented target
  # must use the same allocator, or a matrix it allocates is freed wrongly by instrumented code
  # (ASan: heap-buffer-overflow in Eigen::internal::handmade_aligned_free).
  if(ACCELCAL_SANITIZE MATCHES "address")
    add_compile_options(
      "$<$<BOOL:$<TARGET_PROPERTY:ACCELCAL_UNINSTRUMENTED>>:-DEIGEN_MALLOC_ALREADY_ALIGNED=0>")
  endif()
  add_link_options(-fsanitize=${ACCELCAL_SANITIZE})
endif()

# Full RELRO, as dpkg-buildflags' hardening gives a Debian package: every symbol is bound at
# start and the GOT is then read-only, so a memory bug cannot redirect a library call through
# it. A link option only (objects and the compiler cache are unchanged); lintian's
# hardening-no-bindnow tag names a binary without it.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_link_options(-Wl,-z,relro -Wl,-z,now)
endif()

# Where the optional shared reference data (../shared/data) lives; tests skip without it.
set(ACCELCAL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding reference recordings (xsens/); tests skip where it is absent")

# The build is declared: every source file is named in its own folder's CMakeLists.txt. A file
# no list names would silently not be built (a new test that never runs), so that is an error.
file(GLOB_RECURSE _accelcal_sources RELATIVE ${PROJECT_SOURCE_DIR}
     lib/*.cpp daemon/*.cpp tools/*.cpp tests/*.cpp bench/*.cpp fuzz/*.cpp)
foreach(_source IN LISTS _accelcal_sources)
  get_filename_component(_dir ${_source} DIRECTORY)
  get_filename_component(_name ${_source} NAME)
  file(READ ${PROJECT_SOURCE_DIR}/${_dir}/CMakeLists.txt _list)
  string(FIND "${_list}" "${_name}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "${_source} is not named in ${_dir}/CMakeLists.txt: add it to its "
                        "target's source list (sources are listed, not globbed)")
  endif()
endforeach()

add_subdirectory(lib)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(systemd)
add_subdirectory(man)

if(ACCELCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ACCELCAL_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ACCELCAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(cmake/export.cmake)
include(cmake/packaging.cmake)

install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
