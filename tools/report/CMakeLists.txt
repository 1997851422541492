# The report renderer (Python 3 and Debian's python3-matplotlib): installed as data beside the
# tools, in its own install component so a package can leave it out; the daemon never uses it.
install(FILES render_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/accelcal/report
        COMPONENT report)
