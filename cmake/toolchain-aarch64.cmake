# Cross-compiling for arm64 (Raspberry Pi 3/4/5 with a 64-bit OS) on a Debian host with
# multiarch: g++-aarch64-linux-gnu, and the target's libraries installed as `:arm64` packages
# into /usr/lib/aarch64-linux-gnu beside the host's own (headers are shared in /usr/include).
# Used by tools/ci/cross-arm64.sh; usable by hand:
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# The sysroot is the host itself (multiarch), so search it, but only the arm64 library
# directories: CMAKE_LIBRARY_ARCHITECTURE keeps find_library/find_package out of the host's
# x86_64-linux-gnu ones. Programs (protoc-like tools, pkg-config) are the host's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config must read the arm64 .pc files only.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
unset(ENV{PKG_CONFIG_PATH})

# Test programs (and gtest_discover_tests) run under qemu-user; the caller may set its own
# emulator command (e.g. with -E LD_LIBRARY_PATH=... for libraries outside the usual paths).
if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
  find_program(ACCELCAL_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
  if(ACCELCAL_QEMU_AARCH64)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${ACCELCAL_QEMU_AARCH64})
  endif()
endif()
