add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE accelcal::io accelcal::calib accelcal_warnings
                      benchmark::benchmark)
target_compile_definitions(bench_io PRIVATE ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
