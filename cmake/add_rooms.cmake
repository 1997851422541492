# accelcal_add_rooms([FIRST folder...]): adds every sub-folder of the current source dir that
# has a CMakeLists.txt: the FIRST folders in the order given (what the others build on, e.g.
# tests/common, daemon/gpio), then the library rooms in dependency order, then the rest sorted.
# A folder without a CMakeLists.txt is skipped, so a room can land on its own.
function(accelcal_add_rooms)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "" "FIRST")
  set(ordered ${arg_FIRST} core calib sensor sim io protocol)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  set(rooms "")
  foreach(room IN LISTS ordered children)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${room}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
      list(APPEND rooms ${room})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES rooms)
  foreach(room IN LISTS rooms)
    add_subdirectory(${room})
  endforeach()
endfunction()
