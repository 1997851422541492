add_executable(test_io
  test_sample_reader.cpp
  test_sample_writer.cpp
  test_calibration_json.cpp
  test_calibration_file.cpp
  test_calibration_store.cpp
  test_format_doc.cpp
  test_hostile_files.cpp
  test_hold_store.cpp)
target_link_libraries(test_io PRIVATE accelcal::io accelcal_test_common accelcal_warnings
                      GTest::gtest_main)
target_compile_definitions(test_io PRIVATE
  ACCELCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
include(GoogleTest)
gtest_discover_tests(test_io PROPERTIES LABELS unit)
