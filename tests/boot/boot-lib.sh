# Shared by the boot tests' host runners (run-boot.sh: amd64, arm64/run-boot-arm64.sh): the
# upgrade package, the image's package list, the initramfs and one boot of the disk. Sourced;
# the caller defines fail() and log().

# boot_upgrade_package DEB DIR: the same package rebuilt with version <v>+boottest1 in DIR
# (what a new release looks like to dpkg: same conffile, new version; dpkg-deb -R / -b keeps
# owners and modes). Sets boot_version, boot_upgrade_version and boot_arch.
boot_upgrade_package() {
  local deb=$1 dir=$2 repack
  boot_version=$(dpkg-deb -f "$deb" Version)
  boot_arch=$(dpkg-deb -f "$deb" Architecture)
  boot_upgrade_version="$boot_version+boottest1"
  repack=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-boot-repack.XXXXXX")
  dpkg-deb -R "$deb" "$repack"
  sed -i "s/^Version: .*/Version: $boot_upgrade_version/" "$repack/DEBIAN/control"
  dpkg-deb -Zxz -z1 -b "$repack" "$dir/accelcal_${boot_upgrade_version}_$boot_arch.deb" >/dev/null
  rm -rf "$repack"
}

# boot_depends DEB: the package's Depends for the image, one per line. Depends is
# "a (>= 1), b | c, ...": the first alternative of each, without versions.
boot_depends() {
  dpkg-deb -f "$1" Depends | tr ',' '\n' |
    sed -E 's/\|.*//; s/\(.*\)//; s/:any//; s/[[:space:]]//g' | grep -v '^$'
}

# boot_initramfs OUT KVER BUSYBOX [MODULES_ROOT]: busybox, tests/boot/init.sh as /init and the
# modules that reach the root and the shares (virtio_pci virtio_blk ext4 9pnet_virtio 9p, in
# load order, dependencies first; built-in ones are skipped), from MODULES_ROOT (a kernel
# package unpacked there) or the host's /lib/modules. Built into OUT unless it is there.
boot_initramfs() {
  local out=$1 kver=$2 busybox=$3 root=${4:-} work path m
  [[ -f $out ]] && return 0
  work=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-boot-initramfs.XXXXXX")
  mkdir -p "$work"/{bin,dev,proc,sys,lib/modules}
  cp "$busybox" "$work/bin/busybox"
  cp "$(dirname "${BASH_SOURCE[0]}")/init.sh" "$work/init"
  chmod +x "$work/init"
  for m in virtio_pci virtio_blk ext4 9pnet_virtio 9p; do
    modprobe ${root:+-d "$root"} -S "$kver" --show-depends "$m" ||
      fail "module $m not found for kernel $kver"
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
  mkdir -p "$(dirname "$out")"
  (cd "$work" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) > "$out.tmp"
  mv "$out.tmp" "$out"
  rm -rf "$work"
}

# boot_disk N LABEL QEMU CONSOLE MODULES MACHINE_ARG...: boots $disk ($kernel, $initramfs) with
# phase N of the scenario (the share $results' `phase`) under the QEMU system emulator QEMU
# (TCG; MACHINE_ARG... its -machine and -cpu), the kernel's console on CONSOLE (ttyS0,
# ttyAMA0), MODULES the kernel's modules directory (9p, read-only), within $deadline (a
# $SECONDS value). The console goes to $results/console-N.log and, prefixed with [LABEL], to
# stderr. Fails unless the guest's runner wrote status 0 for that phase.
boot_disk() {
  local n=$1 label=$2 qemu=$3 console_dev=$4 modules=$5
  shift 5
  local console=$results/console-$n.log t_boot=$SECONDS left=$((deadline - SECONDS)) qemu_status
  ((left > 30)) || fail "no time left for boot $n"
  echo "$n" > "$results/phase"
  log "boot $n: $(basename "$kernel") under $qemu $* (-smp ${ACCELCAL_VM_SMP:-2}, ${ACCELCAL_VM_MEMORY:-1536} MiB)"
  set +e
  timeout --foreground -k 10 "$left" nice -n 10 "$qemu" "$@" \
    -smp "${ACCELCAL_VM_SMP:-2}" -m "${ACCELCAL_VM_MEMORY:-1536}" \
    -nodefaults -no-reboot -display none -monitor none \
    -chardev stdio,id=console,signal=off -serial chardev:console \
    -kernel "$kernel" -initrd "$initramfs" \
    -append "console=$console_dev loglevel=4 panic=-1 rdinit=/init systemd.show_status=error" \
    -drive "file=$disk,format=raw,if=virtio,cache=unsafe" \
    -virtfs "local,path=$results,mount_tag=accelcal,security_model=none,multidevs=remap" \
    -virtfs "local,path=$modules,mount_tag=modules,security_model=none,readonly=on,multidevs=remap" \
    < /dev/null 2>&1 | tee "$console" | sed -u "s/^/[$label] /" >&2
  qemu_status=${PIPESTATUS[0]}
  set -e
  echo "boot $n: QEMU ran $((SECONDS - t_boot)) s" >> "$results/results/timings"
  log "boot $n: QEMU exited with $qemu_status after $((SECONDS - t_boot)) s"
  ((qemu_status == 124 || qemu_status == 137)) && fail "boot $n timed out (console: $console)"
  local status_file=$results/results/phase$n.status status
  [[ -f $status_file ]] ||
    fail "boot $n wrote no status: the guest did not reach the scenario (console: $console)"
  status=$(cat "$status_file")
  [[ $status == 0 ]] ||
    fail "boot $n: the scenario failed with status $status (log: $results/results/phase$n.log)"
}
