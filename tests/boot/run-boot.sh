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
version=$(dpkg-deb -f "$deb" Version)
arch=$(dpkg-deb -f "$deb" Architecture)
cp "$deb" "$results/debs/"
# The upgrade: the same package rebuilt with a higher version (what a new release looks like
# to dpkg: same conffile, new version). dpkg-deb -R / -b keeps owners and modes.
upgrade_version="$version+boottest1"
repack=$results/repack
dpkg-deb -R "$deb" "$repack"
sed -i "s/^Version: .*/Version: $upgrade_version/" "$repack/DEBIAN/control"
dpkg-deb -Zxz -z1 -b "$repack" "$results/debs/accelcal_${upgrade_version}_$arch.deb" >/dev/null
rm -rf "$repack"
log "packages: $(basename "$deb") and accelcal_${upgrade_version}_$arch.deb ($((SECONDS - t0)) s)"

# --- the image's package list: the package's Depends, and what the feeder links -----------
# Depends is "a (>= 1), b | c, ...": the first alternative of each, without versions.
mapfile -t depends < <(dpkg-deb -f "$deb" Depends | tr ',' '\n' |
  sed -E 's/\|.*//; s/\(.*\)//; s/:any//; s/[[:space:]]//g' | grep -v '^$')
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
key=$( { cat "$here/init.sh" "$0"; echo "$kver"; } | sha256sum | cut -c1-12)
initramfs=$cache/boot-initramfs/$kver-$key.cpio.gz
if [[ ! -f $initramfs ]]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-boot-initramfs.XXXXXX")
  mkdir -p "$work"/{bin,dev,proc,sys,lib/modules}
  cp "$busybox" "$work/bin/busybox"
  cp "$here/init.sh" "$work/init"
  chmod +x "$work/init"
  # In load order, dependencies first (modprobe --show-depends); built-in ones are skipped.
  for m in virtio_pci virtio_blk ext4 9pnet_virtio 9p; do
    modprobe -S "$kver" --show-depends "$m" || fail "module $m not found for kernel $kver"
  done | awk '$1 == "insmod" { print $2 }' | awk '!seen[$0]++' > "$work/paths"
  while read -r path; do
    m=$(basename "$path"); m=${m%%.ko*}
    case $path in
      *.ko) cp "$path" "$work/lib/modules/$m.ko" ;;
      *.ko.xz) xz -dc "$path" > "$work/lib/modules/$m.ko" ;;
      *.ko.zst) zstd -dcq "$path" > "$work/lib/modules/$m.ko" ;;
      *.ko.gz) gzip -dc "$path" > "$work/lib/modules/$m.ko" ;;
      *) fail "module $path: unknown format" ;;
    esac
    echo "$m" >> "$work/modules.list"
  done < "$work/paths"
  rm "$work/paths"
  mkdir -p "$(dirname "$initramfs")"
  (cd "$work" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) > "$initramfs.tmp"
  mv "$initramfs.tmp" "$initramfs"
  rm -rf "$work"
fi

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
  local n=$1
  local console=$results/console-$n.log t_boot=$SECONDS left=$((deadline - SECONDS))
  ((left > 30)) || fail "no time left for boot $n (--timeout $timeout_s)"
  echo "$n" > "$results/phase"
  log "boot $n: $kernel under QEMU (TCG, -smp ${ACCELCAL_VM_SMP:-2}, ${ACCELCAL_VM_MEMORY:-1536} MiB)"
  set +e
  timeout --foreground -k 10 "$left" nice -n 10 qemu-system-x86_64 \
    -machine q35,accel=tcg -cpu max -smp "${ACCELCAL_VM_SMP:-2}" -m "${ACCELCAL_VM_MEMORY:-1536}" \
    -nodefaults -no-reboot -display none -monitor none \
    -chardev stdio,id=console,signal=off -serial chardev:console \
    -kernel "$kernel" -initrd "$initramfs" \
    -append "console=ttyS0 loglevel=4 panic=-1 rdinit=/init systemd.show_status=error" \
    -drive "file=$disk,format=raw,if=virtio,cache=unsafe" \
    -virtfs "local,path=$results,mount_tag=accelcal,security_model=none,multidevs=remap" \
    -virtfs "local,path=/lib/modules/$kver,mount_tag=modules,security_model=none,readonly=on,multidevs=remap" \
    < /dev/null 2>&1 | tee "$console" | sed -u "s/^/[boot$n] /" >&2
  local qemu_status=${PIPESTATUS[0]}
  set -e
  echo "boot $n: QEMU ran $((SECONDS - t_boot)) s" >> "$results/results/timings"
  log "boot $n: QEMU exited with $qemu_status after $((SECONDS - t_boot)) s"
  ((qemu_status == 124 || qemu_status == 137)) && fail "boot $n timed out (console: $console)"
  local status_file=$results/results/phase$n.status
  [[ -f $status_file ]] || fail "boot $n wrote no status: the guest did not reach the scenario (console: $console)"
  local status
  status=$(cat "$status_file")
  [[ $status == 0 ]] || fail "boot $n: the scenario failed with status $status (log: $results/results/phase$n.log)"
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
