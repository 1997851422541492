# The socket protocol: message types, their JSON codec and a small client connection. Used by
# the daemon, accelctl and third-party C++ clients (as gpsd's clients link libgps).
add_library(accelcal_protocol STATIC messages.cpp codec.cpp command.cpp binary_sample.cpp
            connection.cpp sample_ring.cpp)
add_library(accelcal::protocol ALIAS accelcal_protocol)
target_include_directories(accelcal_protocol PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_protocol PUBLIC accelcal::core nlohmann_json::nlohmann_json
                      PRIVATE accelcal_warnings fmt::fmt)
set_target_properties(accelcal_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
