# A third-party C++ client of accelcald, built against an installed accelcal (check-client.sh):
# what a user's own project would write.
cmake_minimum_required(VERSION 3.25)
project(accelcal_client_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(accelcal 0.1 REQUIRED)
add_executable(client main.cpp)
target_link_libraries(client PRIVATE accelcal::protocol)
