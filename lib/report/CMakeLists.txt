# The calibration report's numbers (a JSON document) and the call of its renderer
# (tools/report/render_report.py, Python and matplotlib: an optional part of the install that
# the daemon never links or runs). Used by `accelcal report` and `accelctl report`.
add_library(accelcal_report STATIC
  report_document.cpp
  report_renderer.cpp)
add_library(accelcal::report ALIAS accelcal_report)
target_include_directories(accelcal_report PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_report PUBLIC accelcal::calib accelcal::io fmt::fmt
                      PRIVATE accelcal_warnings)
# Where the renderer is found: installed beside the binaries (share/accelcal/report), else in
# this source tree (a build that was never installed).
target_compile_definitions(accelcal_report PRIVATE
  ACCELCAL_REPORT_INSTALLED_RENDERER="${CMAKE_INSTALL_FULL_DATADIR}/accelcal/report/render_report.py"
  ACCELCAL_REPORT_SOURCE_RENDERER="${PROJECT_SOURCE_DIR}/tools/report/render_report.py")
