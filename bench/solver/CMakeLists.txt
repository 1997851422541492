add_executable(bench_solver bench_solver.cpp)
target_include_directories(bench_solver PRIVATE ${PROJECT_SOURCE_DIR}/tests/solver)
target_link_libraries(bench_solver PRIVATE accelcal::calib accelcal_warnings benchmark::benchmark)
