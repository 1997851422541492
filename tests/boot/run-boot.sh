#!/usr/bin/env bash
# The boot test: accelcal's Debian package on a minimal Debian 12 system booted with systemd as
# PID 1 under QEMU (TCG), installed as a user installs it (`apt install ./accelcal_*.deb`), with
# the sensor played on i2c-stub by the feeder and the button/LED/data-ready lines on gpio-sim,
# as in tests/vm. Two boots of the same disk:
#   boot 1: install, the install guide's step 4 as written, enable --now, READY, a calibration
#           through the simulated chip and the button, restart, watchdog (SIGSTOP);
#   boot 2: the calibration kept, upgrade to a rebuilt package (edited conffile kept), remove,
#           purge.
# The scenario is tests/boot/guest/scenario.sh (docs/testing-vm.md, "Boot test").
#
# Usage: run-boot.sh --build-dir DIR [--deb FILE] [--timeout SECONDS]
#   --deb FILE   the package to test (default: $ACCELCAL_BOOT_DEB, else `cpack -G DEB` in DIR
#                as tools/ci/lintian.sh does)
# Exit status: 0 pass, 1 fail, 77 (ctest's skip code) ONLY when QEMU cannot start at all.
# Environment: ACCELCAL_VM_CACHE (default ~/.cache/accelcal) holds the image under boot/<key>
# (built by make-image.sh when missing), the initramfs and gpio-sim; ACCELCAL_VM_MEMORY (MiB,
# default 1536), ACCELCAL_VM_SMP (default 2).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
build_dir="" deb=${ACCELCAL_BOOT_DEB:-} timeout_s=1500
while (($#)); do
  case $1 in
    --build-dir) build_dir=$(cd "$2" && pwd); shift 2 ;;
    --deb) deb=$(realpath "$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "run-boot: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -z $deb ]] || deb=$(realpath "$deb")
[[ -n $build_dir ]] || { echo "usage: run-boot.sh --build-dir DIR [--deb FILE] [--timeout S]" >&2; exit 2; }

fail() { echo "run-boot: FAIL: $*" >&2; exit 1; }
log() { echo "run-boot: $*" >&2; }
t_start=$SECONDS
deadline=$((SECONDS + timeout_s))

# --- what the host needs (the same packages as tests/vm) ---------------------------------
source "$source_dir/tests/vm/host-lib.sh"
source "$here/boot-lib.sh"
vm_host_packages qemu-system-x86_64 busybox cpio modinfo
vm_static_busybox
[[ $(id -u) -eq 0 ]] || fail "the boot test runs as root (mmdebstrap --mode=root, the image's owners)"
vm_kernel
vm_qemu_or_skip run-boot "the boot test"

results=$build_dir/boot-results
rm -rf "$results"
mkdir -p "$results"/{debs,bin,guest,results}

# --- the packages: the one under test and a rebuilt one with a bumped version ---------------
t0=$SECONDS
if [[ -z $deb ]]; then
  (cd "$build_dir" && cpack -G DEB -B "$results/cpack" >"$results/cpack.log" 2>&1) ||
    { cat "$results/cpack.log" >&2; fail "cpack -G DEB failed in $build_dir"; }
  debs=("$results"/cpack/accelcal_*.deb)
  [[ ${#debs[@]} -eq 1 && -f ${debs[0]} ]] || fail "cpack made no single accelcal_*.deb: ${debs[*]}"
  deb=${debs[0]}
fi
[[ -f $deb ]] || fail "no package $deb"
cp "$deb" "$results/debs/"
# The upgrade: the same package rebuilt with a higher version.
boot_upgrade_package "$deb" "$results/debs"
version=$boot_version upgrade_version=$boot_upgrade_version arch=$boot_arch
log "packages: $(basename "$deb") and accelcal_${upgrade_version}_$arch.deb ($((SECONDS - t0)) s)"

# --- the image's package list: the package's Depends, and what the feeder links -----------
mapfile -t depends < <(boot_depends "$deb")
feeder=$build_dir/tests/vm/feeder/accelcal_vm_feeder
[[ -x $feeder ]] || fail "$feeder not built (cmake --build $build_dir --target accelcal_vm_feeder)"
feeder_libs=()
while read -r lib; do
  # dpkg knows the path the package ships (/lib/... on a merged /usr), ldd may say either.
  pkg=$({ dpkg -S "$lib" || dpkg -S "$(realpath "$lib")"; } 2>/dev/null | head -1 | cut -d: -f1) ||
    fail "the feeder links $lib, which no package provides"
  feeder_libs+=("$pkg")
done < <(ldd "$feeder" | awk '/=> \// { print $3 }')

cache=${ACCELCAL_VM_CACHE:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/accelcal}
mkdir -p "$cache"
t0=$SECONDS
rootfs=$("$here/make-image.sh" "$cache" "${depends[@]}" "${feeder_libs[@]}") ||
  fail "building the Debian image failed (see above)"
t_image=$((SECONDS - t0))
log "image ready in $t_image s: $rootfs"

gpio_sim_ko=$("$source_dir/tests/vm/build-gpio-sim.sh" "$kver" "$cache") || fail "building gpio-sim failed"

# --- the initramfs: busybox, init.sh, the modules to reach the root and the shares ---------
key=$( { cat "$here/init.sh" "$here/boot-lib.sh"; echo "$kver"; } | sha256sum | cut -c1-12)
initramfs=$cache/boot-initramfs/$kver-$key.cpio.gz
boot_initramfs "$initramfs" "$kver" "$busybox"

# --- the test share: scenario, feeder, gpio-sim, the guide as the user reads it ------------
cp "$here"/guest/* "$results/guest/"
cp "$feeder" "$results/bin/"
cp "$gpio_sim_ko" "$results/bin/gpio-sim.ko"
cp "$source_dir/tests/vm/check_calibration.py" "$results/bin/"
cp "$source_dir/docs/install-raspberry-pi.md" "$results/"
printf 'VERSION=%q\nUPGRADE_VERSION=%q\nARCH=%q\n' "$version" "$upgrade_version" "$arch" \
  > "$results/packages.env"

# The disk: a private copy of the cached image, used by both boots (sparse: a few seconds).
disk=$results/disk.img
cp --sparse=always "$rootfs" "$disk"

boot() {  # boot N: boots the disk with phase N of the scenario; its status in results/
  boot_disk "$1" "boot$1" qemu-system-x86_64 ttyS0 "/lib/modules/$kver" -machine q35,accel=tcg -cpu max
}

boot 1
boot 2
{
  echo "image: $t_image s (cold when built: $(cat "$(dirname "$rootfs")/build-time" 2>/dev/null))"
  echo "whole test: $((SECONDS - t_start)) s"
} >> "$results/results/timings"
sed "s/^/run-boot: timing: /" "$results/results/timings" >&2
rm -f "$disk"
log "PASS"
