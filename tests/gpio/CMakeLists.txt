# Unit tests of the GPIO logic on synthetic edge timings (no hardware, no libgpiod calls).
# The real libgpiod path runs against gpio-sim in the QEMU tests (tests/vm, label vm).
add_executable(accelcal_gpio_tests test_debouncer.cpp test_button_logic.cpp
               test_led_pattern.cpp test_gpio_config.cpp)
target_link_libraries(accelcal_gpio_tests PRIVATE accelcal_gpio_logic accelcal_warnings
                      GTest::gtest_main)
target_include_directories(accelcal_gpio_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
include(GoogleTest)
# Named gpio.<Suite>.<Test> so tools/ci/gpiod2.sh can select them (ctest -R "^gpio\.").
gtest_discover_tests(accelcal_gpio_tests TEST_PREFIX "gpio." PROPERTIES LABELS unit)
