# File formats: the calibration file (JSON, atomic save, a store with history) and the sample
# text reader/writer. Knows nothing of devices or sockets.
add_library(accelcal_io STATIC
  atomic_file.cpp
  calibration_file.cpp
  calibration_json.cpp
  calibration_store.cpp
  format_error.cpp
  gyro_calibration_json.cpp
  hold_store.cpp
  json_fields.cpp
  sample_reader.cpp
  sample_writer.cpp
  utc_time.cpp
  whole_file.cpp)
add_library(accelcal::io ALIAS accelcal_io)
target_include_directories(accelcal_io PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_io PUBLIC accelcal::core nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt accelcal_warnings)
set_target_properties(accelcal_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
