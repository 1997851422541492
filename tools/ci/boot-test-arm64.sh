#!/usr/bin/env bash
# CI stage: the boot test on an emulated arm64 board (tests/boot/arm64/run-boot-arm64.sh) with
# the package tools/ci/cross-arm64.sh --package built (build-arm64/packages). Two boots under
# qemu-system-aarch64 (TCG) of a Debian 12 arm64 image; a cold run first builds that image
# with mmdebstrap through qemu-user (cached in ${ACCELCAL_VM_CACHE:-~/.cache/accelcal}/boot/).
# Exit 77 of the runner (no qemu-system-aarch64 that starts) is a skip, said so; any other
# failure, a missing package among them, fails the stage.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
started=$SECONDS
status=0
"$here/tests/boot/arm64/run-boot-arm64.sh" "$@" || status=$?
if ((status == 77)); then
  echo "boot-test-arm64.sh: SKIPPED (see above)"
  exit 0
fi
((status == 0)) || exit "$status"
echo "boot-test-arm64.sh: done in $((SECONDS - started)) s"
