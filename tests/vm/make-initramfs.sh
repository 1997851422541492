#!/usr/bin/env bash
# Builds the test initramfs: static busybox, init.sh as /init and the virtio + 9p modules of
# KERNEL_VERSION. Cached under CACHE_DIR by kernel version and the hash of init.sh and this file.
# Usage: make-initramfs.sh KERNEL_VERSION CACHE_DIR    (prints the initramfs path on stdout)
set -euo pipefail
kver=$1
cache=$2
here=$(cd "$(dirname "$0")" && pwd)
die() { echo "make-initramfs: FAIL: $*" >&2; exit 1; }

key=$(cat "$here/init.sh" "$0" | sha256sum | cut -c1-12)
out=$cache/initramfs/$kver-$key.cpio.gz
if [[ -f $out ]]; then echo "$out"; exit 0; fi

modules=(virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci
         netfs fscache 9pnet 9pnet_virtio 9p)
work=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-initramfs.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work"/{bin,dev,proc,sys,lib/modules}
cp "$(command -v busybox)" "$work/bin/busybox"
cp "$here/init.sh" "$work/init"
chmod +x "$work/init"
for m in "${modules[@]}"; do
  path=$(modinfo -k "$kver" -n "$m" 2>/dev/null) || die "module $m not found for kernel $kver"
  case $path in
    *.ko) cp "$path" "$work/lib/modules/$m.ko" ;;
    *.ko.xz) xz -dc "$path" > "$work/lib/modules/$m.ko" ;;
    *.ko.zst) zstd -dcq "$path" > "$work/lib/modules/$m.ko" ;;
    *.ko.gz) gzip -dc "$path" > "$work/lib/modules/$m.ko" ;;
    *) die "module $m at $path: unknown format" ;;
  esac
done
mkdir -p "$(dirname "$out")"
(cd "$work" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) > "$out.tmp"
mv "$out.tmp" "$out"
echo "make-initramfs: built $out" >&2
echo "$out"
