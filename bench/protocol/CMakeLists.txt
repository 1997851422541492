# The shared-memory sample ring: the writer's cost per publish, and delivery to 64 reader
# threads at 1 kHz (latency from publish to reader, the writer's CPU share).
find_package(Threads REQUIRED)
add_executable(bench_protocol bench_sample_ring.cpp)
target_link_libraries(bench_protocol PRIVATE accelcal::protocol benchmark::benchmark
                      Threads::Threads accelcal_warnings)
