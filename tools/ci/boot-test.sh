#!/usr/bin/env bash
# CI stage: the systemd boot test (ctest -L boot, tests/boot/run-boot.sh) in tools/test.sh's
# build tree. It tests the package tools/ci/lintian.sh built (build/packages) when that is there,
# else builds it with cpack. A cold run builds the Debian 12 image with mmdebstrap first
# (cached in ${ACCELCAL_VM_CACHE:-~/.cache/accelcal}/boot/).
# Usage: tools/ci/boot-test.sh [--build-dir DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build="$here/build"
if [[ "${1:-}" == "--build-dir" ]]; then build=$2; shift 2; fi
debs=("$build"/packages/accelcal_*.deb)
if [[ -f ${debs[0]} ]]; then
  export ACCELCAL_BOOT_DEB=${debs[0]}
fi
started=$SECONDS
ctest --test-dir "$build" -L boot --output-on-failure
echo "boot-test.sh: done in $((SECONDS - started)) s"
