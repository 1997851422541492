#!/usr/bin/env bash
# The boot test on an emulated Raspberry Pi-class board: Debian 12 arm64 booted with systemd as
# PID 1 under qemu-system-aarch64 (-machine virt, TCG: every arm64 instruction emulated), the
# arm64 package from tools/ci/cross-arm64.sh --package installed with apt, and the reduced
# scenario of tests/boot/arm64/scenario.sh (what it keeps and cuts is said there). The kernel is
# Debian's arm64 one, unpacked on the host (its modules reach the guest over 9p, as the amd64
# boot test's do); the root image is make-image.sh's, built for arm64 through qemu-user.
#
# Usage: run-boot-arm64.sh [--deb FILE] [--timeout SECONDS]
#   --deb FILE  the arm64 package (default: build-arm64/packages/accelcal_*_arm64.deb)
# Exit status: 0 pass, 1 fail (also: no package), 77 (a skip) ONLY when qemu-system-aarch64
# cannot start at all.
# Environment: ACCELCAL_VM_CACHE (default ~/.cache/accelcal) keeps the image, the kernel and the
# initramfs; ACCELCAL_VM_MEMORY (MiB, default 1536), ACCELCAL_VM_SMP (default 2).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../../.." && pwd)
deb="" timeout_s=3000
while (($#)); do
  case $1 in
    --deb) deb=$(realpath "$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "run-boot-arm64: unknown argument $1" >&2; exit 2 ;;
  esac
done
fail() { echo "run-boot-arm64: FAIL: $*" >&2; exit 1; }
log() { echo "run-boot-arm64: $*" >&2; }
source "$here/../boot-lib.sh"
source "$source_dir/tests/vm/host-lib.sh"
t_start=$SECONDS
deadline=$((SECONDS + timeout_s))
[[ $(id -u) -eq 0 ]] || fail "runs as root (mmdebstrap --mode=root, binfmt_misc)"

if [[ -z $deb ]]; then
  shopt -s nullglob
  debs=("$source_dir"/build-arm64/packages/accelcal_*_arm64.deb)
  shopt -u nullglob
  ((${#debs[@]} == 1)) ||
    fail "no single build-arm64/packages/accelcal_*_arm64.deb: run tools/ci/cross-arm64.sh --package first, or pass --deb"
  deb=${debs[0]}
fi
[[ $(dpkg-deb -f "$deb" Architecture) == arm64 ]] || fail "$deb is not an arm64 package"

need=()
command -v qemu-system-aarch64 >/dev/null || need+=(qemu-system-arm)
command -v cpio >/dev/null || need+=(cpio)
command -v depmod >/dev/null || need+=(kmod)
if ((${#need[@]})); then
  DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
    --no-install-recommends "${need[@]}" >&2 || fail "apt-get install ${need[*]} failed"
fi
vm_qemu_or_skip run-boot-arm64 "the arm64 boot test" qemu-system-aarch64
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  dpkg --add-architecture arm64
  apt-get -o DPkg::Lock::Timeout=600 update -qq >&2 || fail "apt-get update failed"
fi

cache=${ACCELCAL_VM_CACHE:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/accelcal}
mkdir -p "$cache/boot-arm64"

# --- Debian's arm64 kernel and a static arm64 busybox, unpacked on the host -----------------
t0=$SECONDS
kpkg=$(apt-cache depends linux-image-arm64:arm64 | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
[[ -n $kpkg ]] || fail "no arm64 kernel package behind linux-image-arm64"
kver=${kpkg#linux-image-}; kver=${kver%:arm64}
kdir=$cache/boot-arm64/kernel-$kver
if [[ ! -f $kdir/done ]]; then
  rm -rf "$kdir" && mkdir -p "$kdir/debs"
  (cd "$kdir/debs" && apt-get download "$kpkg" busybox-static:arm64 >&2) || fail "apt-get download failed"
  dpkg-deb -x "$kdir"/debs/linux-image-*.deb "$kdir/root"
  dpkg-deb -x "$kdir"/debs/busybox-static_*.deb "$kdir/busybox"
  depmod -b "$kdir/root" "$kver" || fail "depmod for $kver failed"
  touch "$kdir/done"
fi
kernel=$kdir/root/boot/vmlinuz-$kver
modules=$kdir/root/lib/modules/$kver
[[ -f $kernel && -d $modules ]] || fail "no kernel or modules in $kdir"

key=$( { cat "$source_dir/tests/boot/init.sh" "$source_dir/tests/boot/boot-lib.sh"; echo "$kver"; } |
  sha256sum | cut -c1-12)
initramfs=$cache/boot-arm64/initramfs-$kver-$key.cpio.gz
boot_initramfs "$initramfs" "$kver" "$kdir/busybox/bin/busybox" "$kdir/root"
t_kernel=$((SECONDS - t0))

# --- the image: the package's Depends, for arm64 -------------------------------------------
mapfile -t depends < <(boot_depends "$deb")
t0=$SECONDS
rootfs=$(ACCELCAL_IMAGE_ARCH=arm64 "$source_dir/tests/boot/make-image.sh" "$cache" "${depends[@]}") ||
  fail "building the arm64 image failed (see above)"
t_image=$((SECONDS - t0))
log "kernel $kver ($t_kernel s), image $rootfs ($t_image s)"

results=$source_dir/build-arm64/boot-results
rm -rf "$results"
mkdir -p "$results"/{debs,guest,results}
cp "$deb" "$results/debs/"
boot_upgrade_package "$deb" "$results/debs"
printf 'VERSION=%q\nUPGRADE_VERSION=%q\n' "$boot_version" "$boot_upgrade_version" > "$results/packages.env"
cp "$source_dir/tests/boot/guest/run-phase.sh" "$source_dir/tests/boot/guest/guest-lib.sh" \
  "$results/guest/"
cp "$here/scenario.sh" "$results/guest/scenario.sh"
disk=$results/disk.img
cp --sparse=always "$rootfs" "$disk"

boot() {  # boot N: boots the disk with phase N of the scenario; its status in results/
  boot_disk "$1" "arm64 boot$1" qemu-system-aarch64 ttyAMA0 "$modules" -machine virt -cpu max
}
boot 1
boot 2
{
  echo "kernel and initramfs: $t_kernel s; image: $t_image s (cold when built: $(cat "$(dirname "$rootfs")/build-time" 2>/dev/null))"
  echo "whole test: $((SECONDS - t_start)) s"
} >> "$results/results/timings"
sed "s/^/run-boot-arm64: timing: /" "$results/results/timings" >&2
rm -f "$disk"
log "PASS"
