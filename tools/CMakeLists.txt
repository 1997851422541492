# Every sub-folder with a CMakeLists.txt is one room (cmake/add_rooms.cmake).
accelcal_add_rooms()
