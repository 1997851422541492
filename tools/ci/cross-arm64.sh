#!/usr/bin/env bash
# Cross-builds accelcal for arm64 (Raspberry Pi 3/4/5, 64-bit OS) with Debian's multiarch and
# runs the unit tests (ctest -L unit) under qemu-user. Idempotent: a second run installs
# nothing, extracts nothing and rebuilds only what changed.
#
# Usage: tools/ci/cross-arm64.sh [--build-dir DIR] [--package] [ctest arguments...]
#   --package   also build the arm64 .deb (cpack -G DEB) into DIR
#
# How the arm64 libraries get here: `dpkg --add-architecture arm64`, then the `:arm64` -dev
# packages are installed beside the host's. A few packages cannot be: on Debian 12 glog and
# gflags are not "Multi-Arch: same", so installing their :arm64 variant would remove the host's
# (and with them the host's Ceres). Those, and whatever depends on them (Ceres), are found by
# a dry run (`apt-get -s` reports a removal) and are unpacked instead into DIR/arm64-extra,
# which the build searches first and qemu loads libraries from. The host is never changed
# beyond adding packages.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build="$here/build-arm64"
package=0
while (($#)); do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --package) package=1; shift ;;
    *) break ;;
  esac
done
extra="$build/arm64-extra"
multiarch=aarch64-linux-gnu
jobs=${ACCELCAL_JOBS:-2}

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
apt_get() {
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 "$@"
}
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
log() { echo "cross-arm64: $*"; }

# Host tools, and the target's libraries the project links (see tools/install-deps.sh).
host_packages=(g++-aarch64-linux-gnu qemu-user-static dpkg-dev cmake ninja-build pkg-config
               help2man pandoc)
# Architecture-independent ones (Eigen, nlohmann-json, CLI11) are the host's packages.
target_dev=(libceres-dev libtomlplusplus-dev libfmt-dev libspdlog-dev libgtest-dev libgmock-dev
            libgpiod-dev libsystemd-dev liburing-dev libmosquitto-dev)

started=$(date +%s)

# --- 1. Packages -------------------------------------------------------------------------
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  log "adding the arm64 architecture"
  "${sudo_cmd[@]}" dpkg --add-architecture arm64
  rm -f "$build/.arm64-packages-done"
fi
stamp="$build/.arm64-packages-done"
if [[ ! -f "$stamp" ]] || ! installed g++-aarch64-linux-gnu; then
  apt_get update -qq
  missing=()
  for p in "${host_packages[@]}"; do installed "$p" || missing+=("$p"); done
  if ((${#missing[@]})); then
    log "installing host tools: ${missing[*]}"
    apt_get install -y -qq --no-install-recommends "${missing[@]}"
  fi

  # Sort the target packages (and, for those that cannot be installed, their dependencies)
  # into "install with apt" and "unpack into $extra".
  declare -A seen=()
  to_install=()
  to_extract=()
  would_remove() {  # does installing $1:arm64 remove anything of the host's?
    apt-get install -s --no-install-recommends "$1:arm64" 2>/dev/null | grep -q '^Remv'
  }
  classify() {
    local p=$1
    [[ -n "${seen[$p]:-}" ]] && return 0
    seen[$p]=1
    if installed "$p:arm64"; then return 0; fi
    # Architecture-independent packages ("all") are satisfied by the host's.
    local arch
    arch=$(apt-cache show "$p:arm64" 2>/dev/null | sed -n 's/^Architecture: //p' | head -1)
    if [[ "$arch" == all ]]; then
      installed "$p" || to_install+=("$p")
      return 0
    fi
    if ! would_remove "$p"; then
      to_install+=("$p:arm64")
      return 0
    fi
    to_extract+=("$p")
    local dep
    for dep in $(apt-cache depends --no-recommends --no-suggests --no-conflicts --no-breaks \
                   --no-replaces --no-enhances "$p:arm64" 2>/dev/null |
                 sed -n 's/^ *|\{0,1\}Depends: \([^<][^ ]*\).*/\1/p' | sed 's/:arm64$//' |
                 sort -u); do
      classify "$dep"
    done
  }
  for p in "${target_dev[@]}"; do classify "$p"; done

  if ((${#to_install[@]})); then
    log "installing: ${to_install[*]}"
    apt_get install -y -qq --no-install-recommends "${to_install[@]}"
  fi
  rm -rf "$extra" "$build/arm64-debs"
  mkdir -p "$extra" "$build/arm64-debs"
  if ((${#to_extract[@]})); then
    log "not co-installable with the host's, unpacking into $extra: ${to_extract[*]}"
    (cd "$build/arm64-debs" &&
       apt-get download -qq -o APT::Sandbox::User=root "${to_extract[@]/%/:arm64}")
    for deb in "$build"/arm64-debs/*.deb; do
      dpkg-deb -x "$deb" "$extra"
      # Their shlibs tell the .deb's Depends which package provides each library.
      dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./shlibs 2>/dev/null >>"$extra/shlibs.local" || true
    done
    # The -dev packages' .so links are absolute (/usr/lib/...): point them into $extra.
    find "$extra" -type l -lname '/*' | while read -r link; do
      ln -sfn "$extra$(readlink "$link")" "$link"
    done
  fi
  touch "$stamp"
fi
packages_done=$(date +%s)

# --- 2. Configure and build ------------------------------------------------------------
libdir="$extra/usr/lib/$multiarch"
emulator="$(command -v qemu-aarch64-static || command -v qemu-aarch64)"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Release (-O3) as a user builds it (warnings not errors, the default): CI's Release build,
# beside the native RelWithDebInfo one where warnings are errors. GCC 12 at -O3 has false
# positives (-Wrestrict, -Warray-bounds) that must not stop a user's build.
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DACCELCAL_WERROR=OFF "${launcher[@]}" \
  -DCMAKE_TOOLCHAIN_FILE="$here/cmake/toolchain-aarch64.cmake" \
  -DCMAKE_INSTALL_PREFIX=/usr -DCMAKE_INSTALL_SYSCONFDIR=/etc \
  -DCMAKE_PREFIX_PATH="$extra/usr" \
  -DCMAKE_INCLUDE_PATH="$extra/usr/include" \
  -DCMAKE_EXE_LINKER_FLAGS="-Wl,-rpath-link,$libdir" \
  -DCMAKE_SHARED_LINKER_FLAGS="-Wl,-rpath-link,$libdir" \
  "-DCMAKE_CROSSCOMPILING_EMULATOR=$emulator;-E;LD_LIBRARY_PATH=$libdir" \
  -DACCELCAL_ARM64_SHLIBS_LOCAL="$extra/shlibs.local" \
  -DACCELCAL_BUILD_BENCHMARKS=OFF -DACCELCAL_BUILD_TESTS=ON >"$build.configure.log" ||
  { cat "$build.configure.log"; exit 1; }

# Only the test programs (every executable under tests/) and what they link: the unit tests
# need no daemon, tools or benchmarks. Ninja names each target by its output path.
mapfile -t test_targets < <(ninja -C "$build" -t targets all 2>/dev/null |
  sed -n 's/^\(tests\/[^:]*\): CXX_EXECUTABLE_LINKER__.*/\1/p' | sort -u)
if ((${#test_targets[@]} == 0)); then
  log "no test programs found"; exit 1
fi
targets=("${test_targets[@]}")
if ((package)); then targets=(all); fi
if ((package)); then
  log "building everything (for the package)"
else
  log "building ${#test_targets[@]} test programs"
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
built=$(date +%s)

# --- 3. Unit tests under qemu-user -------------------------------------------------------
# Unit tests that cannot pass here for reasons outside the arm64 build (set
# ACCELCAL_ARM64_CTEST_EXCLUDE to another regex, or to "" to run them all):
# - LinuxI2cBus.NotAnAdapterIsSaidSo: qemu-user does not translate the I2C ioctls and answers
#   ENOSYS where the kernel says ENOTTY (an emulator limit; the bus is tested on a real kernel
#   by the vm tests).
exclude=${ACCELCAL_ARM64_CTEST_EXCLUDE-'^LinuxI2cBus\.NotAnAdapterIsSaidSo$'}
cd "$build"
status=0
ctest -L unit ${exclude:+-E "$exclude"} --output-on-failure -j "$jobs" "$@" || status=$?
tested=$(date +%s)
log "timings: packages $((packages_done - started)) s, build $((built - packages_done)) s," \
    "unit tests under qemu $((tested - built)) s"
if ((status)); then exit "$status"; fi

if ((package)); then
  cpack -G DEB -B "$build/packages"
  for deb in "$build"/packages/*.deb; do
    dpkg-deb -f "$deb" Package Version Architecture Depends
  done
fi
