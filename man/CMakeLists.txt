# Manual pages, generated at build time from their one source each, so they cannot drift:
# the programs' pages from their own --help/--version (make-program-page.sh, help2man; each
# subcommand's --help becomes a subsection), accelcald.toml(5) from docs/configuration.md
# (make-config-page.sh, pandoc). A new program is one accelcal_program_page() line and its
# NAME.h2m (what --help cannot say: FILES, EXIT STATUS, SEE ALSO).
find_program(ACCELCAL_HELP2MAN help2man REQUIRED)
find_program(ACCELCAL_PANDOC pandoc REQUIRED)
find_program(ACCELCAL_GZIP gzip REQUIRED)

# In a cross build the programs run under the emulator (CMAKE_CROSSCOMPILING_EMULATOR).
set(_runner "")
if(CMAKE_CROSSCOMPILING)
  set(_runner ${CMAKE_CROSSCOMPILING_EMULATOR})
endif()

set(ACCELCAL_MAN_PAGES "")
# accelcal_program_page(TARGET SECTION "WHAT IT IS"): TARGET.SECTION.gz into man/manSECTION.
function(accelcal_program_page target section what)
  set(page ${CMAKE_CURRENT_BINARY_DIR}/${target}.${section})
  add_custom_command(
    OUTPUT ${page}.gz
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make-program-page.sh ${target} ${section} ${what}
            ${PROJECT_VERSION} ${page}
            ${_runner} $<TARGET_FILE:${target}>
    COMMAND ${ACCELCAL_GZIP} -9nf ${page}
    DEPENDS ${target} make-program-page.sh ${target}.h2m
    COMMENT "Manual page ${target}(${section}) from ${target} --help"
    VERBATIM)
  install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  set(ACCELCAL_MAN_PAGES ${ACCELCAL_MAN_PAGES} ${page}.gz PARENT_SCOPE)
endfunction()

accelcal_program_page(accelcald 8 "field calibration daemon for MPU6050 accelerometers")
accelcal_program_page(accelctl 1 "client of accelcald: status, calibration, samples")
accelcal_program_page(accelcal 1 "offline calibration of recorded accelerometer data")
accelcal_program_page(accelcal-gpio-probe 1 "check the GPIO button, LED and data-ready wiring")
accelcal_program_page(accelcal-mqtt 1 "publish accelcald's state and samples over MQTT")

set(_config_page ${CMAKE_CURRENT_BINARY_DIR}/accelcald.toml.5)
add_custom_command(
  OUTPUT ${_config_page}.gz
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make-config-page.sh ${PROJECT_SOURCE_DIR}/docs/configuration.md
          ${PROJECT_VERSION} ${_config_page}
  COMMAND ${ACCELCAL_GZIP} -9nf ${_config_page}
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/configuration.md make-config-page.sh
  COMMENT "Manual page accelcald.toml(5) from docs/configuration.md"
  VERBATIM)
install(FILES ${_config_page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)

add_custom_target(accelcal_man_pages ALL DEPENDS ${ACCELCAL_MAN_PAGES} ${_config_page}.gz)
