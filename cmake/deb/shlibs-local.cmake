# CPack pre-build script: dpkg-shlibdeps runs in the staging directory and reads
# debian/shlibs.local there, which names the packages of libraries dpkg does not know.
if(CPACK_ACCELCAL_SHLIBS_LOCAL AND EXISTS "${CPACK_ACCELCAL_SHLIBS_LOCAL}")
  file(MAKE_DIRECTORY "${CPACK_TEMPORARY_DIRECTORY}/debian")
  file(COPY_FILE "${CPACK_ACCELCAL_SHLIBS_LOCAL}" "${CPACK_TEMPORARY_DIRECTORY}/debian/shlibs.local")
endif()
