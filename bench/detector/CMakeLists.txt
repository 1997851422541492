add_executable(bench_detector bench_static_detector.cpp bench_health_monitor.cpp)
target_link_libraries(bench_detector PRIVATE accelcal::calib accelcal::sim accelcal_warnings
                      benchmark::benchmark)
target_compile_definitions(bench_detector PRIVATE
                           ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
