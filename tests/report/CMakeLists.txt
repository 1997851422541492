# The report as a person sees it: rendered by headless Chromium at a phone and a desktop width
# (tools/install-deps.sh installs chromium and python3-matplotlib; the test skips, exit 77,
# where either is missing), and its bad inputs.
add_test(NAME report.browser
         COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
                 $<TARGET_FILE:accelcal>)
set_tests_properties(report.browser PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT 600)
add_test(NAME report.bad_input
         COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
                 --bad-input $<TARGET_FILE:accelcal>)
set_tests_properties(report.bad_input PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME report.gyro
         COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
                 --gyro ${ACCELCAL_SHARED_DATA_DIR} $<TARGET_FILE:accelcal>)
set_tests_properties(report.gyro PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME report.temperature
         COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
                 --temperature $<TARGET_FILE:accelcal>)
set_tests_properties(report.temperature PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT 300)
# The report's numbers in C++ (the temperature curve and its band).
add_executable(test_report_document test_report_document.cpp)
target_link_libraries(test_report_document PRIVATE accelcal::report accelcal_warnings
                      GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_report_document PROPERTIES LABELS unit)
