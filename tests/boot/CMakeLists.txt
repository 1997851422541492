# The boot test (ctest label `boot`, test boot.systemd): the Debian package installed with apt on
# a minimal Debian 12 booted with systemd as PID 1 under QEMU, two boots (run-boot.sh,
# docs/testing-vm.md "Boot test"). It builds its image with mmdebstrap on the first run (cached
# afterwards), so it is not part of tools/test.sh's ctest run: CI runs it as its own stage,
# tools/ci/boot-test.sh. Needs the feeder of tests/vm, so it goes with ACCELCAL_VM_TESTS.
set(ACCELCAL_BOOT_TESTS ON CACHE BOOL "Register the systemd boot test (ctest label boot)")
if(CMAKE_CROSSCOMPILING OR NOT ACCELCAL_BOOT_TESTS OR NOT ACCELCAL_VM_TESTS)
  return()
endif()
add_test(NAME boot.systemd
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-boot.sh --build-dir ${CMAKE_BINARY_DIR}
                 --timeout 1500)
# One VM at a time (RESOURCE_LOCK shared with tests/vm): each guest uses both cores.
set_tests_properties(boot.systemd PROPERTIES LABELS boot SKIP_RETURN_CODE 77 TIMEOUT 1600
                     RESOURCE_LOCK accelcal_qemu)
