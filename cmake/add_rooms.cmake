# accelcal_add_rooms(): adds every sub-folder of the current source dir that has a
# CMakeLists.txt, the library rooms first in dependency order, then the rest sorted. A folder
# without one is skipped, so a room can land on its own.
function(accelcal_add_rooms)
  set(ordered core calib sensor sim io protocol)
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
