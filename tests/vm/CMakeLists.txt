# Real-kernel tests: each scenario boots Debian's kernel under QEMU (run-vm.sh) against real
# i2c-dev and GPIO character devices. They FAIL when a step breaks and skip (exit 77) only when
# QEMU cannot start on the machine at all, which run-vm.sh says loudly.
set(ACCELCAL_VM_TESTS ON CACHE BOOL "Register the QEMU real-kernel tests (ctest label vm)")
if(NOT ACCELCAL_VM_TESTS)
  return()
endif()

add_subdirectory(feeder)

# Registers scenarios/<name>.sh as the ctest test vm.<name>. DEPENDS: build targets the
# scenario runs inside the guest (they must exist in the build tree before ctest runs).
function(accelcal_vm_test name)
  cmake_parse_arguments(arg "" "TIMEOUT" "ARGS;LABELS" ${ARGN})
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 480)
  endif()
  math(EXPR guest_timeout "${arg_TIMEOUT} - 30")
  add_test(NAME vm.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vm.sh --build-dir ${CMAKE_BINARY_DIR}
                   --name ${name} --timeout ${guest_timeout}
                   ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/${name}.sh ${arg_ARGS})
  # One VM at a time: the machine has 2 cores and each guest uses both.
  set_tests_properties(vm.${name} PROPERTIES LABELS "vm;${arg_LABELS}" SKIP_RETURN_CODE 77
                       TIMEOUT ${arg_TIMEOUT} RESOURCE_LOCK accelcal_qemu)
endfunction()

accelcal_vm_test(smoke)
accelcal_vm_test(sensor_stub)
# Label gpio: tools/ci/gpiod2.sh runs these again in its libgpiod 2 build.
accelcal_vm_test(gpio_lines LABELS gpio)
accelcal_vm_test(daemon_i2c LABELS gpio TIMEOUT 900)
