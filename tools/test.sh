#!/usr/bin/env bash
# The test command: installs what is needed, builds everything, runs every test (unit,
# integration against the real daemon, and the QEMU real-kernel tests, label `vm`). Not the
# systemd boot test (label `boot`: it builds a Debian image on its first run and boots it
# twice, minutes more): tools/ci/boot-test.sh runs it, as CI does.
# Usage: tools/test.sh [--build-dir DIR] [ctest arguments...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
if [[ "${1:-}" == "--build-dir" ]]; then build=$2; shift 2; fi

"$here/tools/install-deps.sh" --vm
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DACCELCAL_WERROR=ON \
  "${launcher[@]}"
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)" -LE boot "$@"
