# accelcald under load: 1 kHz on the simulated sensor, 64 watching clients (and a stalled one),
# or reading the shared-memory sample ring (?WATCH shm), measuring the daemon's CPU and RSS from /proc and the sample-to-client latency.
add_executable(bench_daemon bench_fanout.cpp)
target_link_libraries(bench_daemon PRIVATE accelcal::protocol benchmark::benchmark accelcal_warnings)
target_compile_definitions(bench_daemon PRIVATE ACCELCALD_PATH="$<TARGET_FILE:accelcald>")
add_dependencies(bench_daemon accelcald)
