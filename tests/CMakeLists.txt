# Every sub-folder with a CMakeLists.txt is one room (cmake/add_rooms.cmake); tests/common (the
# shared header-only helpers, target accelcal_test_common) comes first.
accelcal_add_rooms(FIRST common)
