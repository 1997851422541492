# The installed C++ interface (cmake/export.cmake): a client project finds it with
# find_package(accelcal) in a temporary prefix, links accelcal::protocol, builds and runs.
# Not in a cross build: the client is built and run with the host's tools.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_test(NAME install.find_package_client
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-client.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CXX_COMPILER} ${CMAKE_GENERATOR})
set_tests_properties(install.find_package_client PROPERTIES LABELS integration TIMEOUT 180)
