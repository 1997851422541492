# libFuzzer harnesses over the parsers that take input from outside (issue 15): the socket's
# command parser and client decoder, the CSV sample reader, the calibration reader (with a
# round-trip oracle) and the daemon's TOML configuration. Built only with -DACCELCAL_FUZZ=ON and
# clang (tools/ci/fuzz.sh: its own build directory, ASan + UBSan, only these targets); seed and
# regression inputs in corpus/<harness>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ACCELCAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

function(accelcal_fuzzer name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
endfunction()

accelcal_fuzzer(fuzz_command fuzz_command.cpp)
target_link_libraries(fuzz_command PRIVATE accelcal::protocol accelcal_warnings)

accelcal_fuzzer(fuzz_decode fuzz_decode.cpp)
target_link_libraries(fuzz_decode PRIVATE accelcal::protocol accelcal_warnings)

accelcal_fuzzer(fuzz_samples fuzz_samples.cpp)
target_link_libraries(fuzz_samples PRIVATE accelcal::io accelcal_warnings)

accelcal_fuzzer(fuzz_calibration fuzz_calibration.cpp)
target_link_libraries(fuzz_calibration PRIVATE accelcal::io accelcal_warnings)

# The configuration reader alone (not the whole daemon core): its sources and what they use.
accelcal_fuzzer(fuzz_config fuzz_config.cpp ${PROJECT_SOURCE_DIR}/daemon/config.cpp
                ${PROJECT_SOURCE_DIR}/daemon/peer_access.cpp)
target_link_libraries(fuzz_config PRIVATE accelcal::io PkgConfig::TOMLPP fmt::fmt
                      accelcal_warnings)

add_custom_target(fuzzers DEPENDS fuzz_command fuzz_decode fuzz_samples fuzz_calibration
                                  fuzz_config)
