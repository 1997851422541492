#!/usr/bin/env bash
# Builds the boot test's Debian 12 root file system image with mmdebstrap from Debian's archive
# (bookworm, bookworm-updates, bookworm-security): systemd as PID 1, udev, kmod, i2c-tools,
# gpiod, sudo, python3, the packages named on the command line (the accelcal package's runtime
# dependencies) and the boot test's runner unit. No kernel: the guest boots the host's (amd64)
# or one the runner unpacks on the host (arm64: an arm64 kernel package's postinst would build
# an initramfs under qemu-user, more than 20 minutes here).
#
# Usage: [ACCELCAL_IMAGE_ARCH=arm64] make-image.sh CACHE_DIR PACKAGE...   (prints the image's path)
# ACCELCAL_IMAGE_ARCH: the image's Debian architecture (default the host's); a foreign one is
# built through qemu-user (qemu-user-static, binfmt_misc; installed and registered here).
# The image (an ext4 file system, raw, sparse) is cached in CACHE_DIR/boot/<key>/rootfs.img,
# where <key> hashes the sorted package list and this script; a second run costs nothing.
# Several runs may ask at once: one builds, the others wait (flock).
set -euo pipefail
cache=$1
shift
die() { echo "make-image: FAIL: $*" >&2; exit 1; }
log() { echo "make-image: $*" >&2; }

host_arch=$(dpkg --print-architecture)
arch=${ACCELCAL_IMAGE_ARCH:-$host_arch}
base=(systemd systemd-sysv udev kmod i2c-tools gpiod sudo python3)
mapfile -t packages < <(printf '%s\n' "${base[@]}" "$@" | sort -u)
key=$( { printf '%s\n' "${packages[@]}"; cat "$0"; } | sha256sum | cut -c1-16)
[[ $arch == "$host_arch" ]] || key=$arch-$key
dir=$cache/boot/$key
image=$dir/rootfs.img
mkdir -p "$dir"
exec 9>"$dir/lock"
flock 9
if [[ -f $image ]]; then
  log "cached $image"
  echo "$image"
  exit 0
fi

if ! command -v mmdebstrap >/dev/null || ! command -v mke2fs >/dev/null; then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  log "installing mmdebstrap"
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 \
    install -y -qq --no-install-recommends mmdebstrap e2fsprogs >&2 || die "apt-get install mmdebstrap failed"
fi
# mmdebstrap in root mode (it creates device nodes and chowns): the boot test runs as root.
[[ $(id -u) -eq 0 ]] || die "building the image needs root (mmdebstrap --mode=root)"
if [[ $arch != "$host_arch" ]]; then
  # The image's maintainer scripts run under qemu-user: the binfmt_misc handler for $arch.
  command -v arch-test >/dev/null && [[ -d /usr/libexec/qemu-binfmt ]] ||
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
      --no-install-recommends qemu-user-static arch-test >&2 || die "apt-get install qemu-user-static failed"
  mountpoint -q /proc/sys/fs/binfmt_misc ||
    mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc || die "cannot mount binfmt_misc"
  qemu_name=$(case $arch in arm64) echo aarch64 ;; armhf) echo arm ;; *) echo "$arch" ;; esac)
  if [[ ! -e /proc/sys/fs/binfmt_misc/qemu-$qemu_name ]]; then
    cat "/usr/lib/binfmt.d/qemu-$qemu_name.conf" > /proc/sys/fs/binfmt_misc/register ||
      die "cannot register qemu-$qemu_name with binfmt_misc"
  fi
  arch-test "$arch" >&2 || die "$arch binaries do not run here (arch-test $arch)"
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-boot-image.XXXXXX")
trap 'rm -rf "$work"' EXIT
root=$work/root
started=$SECONDS
log "mmdebstrap bookworm with: ${packages[*]}"
mirror=http://deb.debian.org
# The runner unit: runs the scenario the host put on the test share (mounted by the test's
# initramfs at /mnt/accelcal-boot) once the system is up, then powers off either way.
runner='[Unit]
Description=accelcal boot test: the scenario step of this boot
ConditionPathExists=/mnt/accelcal-boot/phase
After=multi-user.target
SuccessAction=poweroff
FailureAction=poweroff

[Service]
Type=oneshot
ExecStart=/mnt/accelcal-boot/guest/run-phase.sh
StandardOutput=journal+console
StandardError=journal+console
TimeoutStartSec=infinity

[Install]
WantedBy=multi-user.target'
nice -n 10 mmdebstrap --variant=apt --mode=root --format=directory --architectures="$arch" \
  --aptopt='Acquire::Check-Valid-Until "false"' \
  --include="$(IFS=,; echo "${packages[*]}")" \
  --customize-hook='echo accelcal-boot > "$1/etc/hostname"' \
  --customize-hook='printf "127.0.0.1\tlocalhost\n127.0.1.1\taccelcal-boot\n" > "$1/etc/hosts"' \
  --customize-hook='printf "/dev/vda / ext4 defaults 0 1\n" > "$1/etc/fstab"' \
  --customize-hook="printf '%s\n' '$runner' > \"\$1/etc/systemd/system/accelcal-boottest.service\"" \
  --customize-hook='ln -s /etc/systemd/system/accelcal-boottest.service "$1/etc/systemd/system/multi-user.target.wants/"' \
  --customize-hook='for t in apt-daily.timer apt-daily-upgrade.timer; do ln -sf /dev/null "$1/etc/systemd/system/$t"; done' \
  --customize-hook='mkdir -p "$1/mnt/accelcal-boot" "$1/var/log/journal"' \
  bookworm "$root" \
  "deb $mirror/debian bookworm main" \
  "deb $mirror/debian bookworm-updates main" \
  "deb $mirror/debian-security bookworm-security main" >&2 || die "mmdebstrap failed"
t_strap=$((SECONDS - started))
# Room for the package, its upgrade and the journal: the tree plus 1 GiB.
size_mb=$(( $(du -sm "$root" | cut -f1) + 1024 ))
nice -n 10 mke2fs -q -t ext4 -L accelcal-root -d "$root" "$work/rootfs.img" "${size_mb}M" >&2 \
  || die "mke2fs -d failed"
mv "$work/rootfs.img" "$image"
printf '%s\n' "${packages[@]}" > "$dir/packages"
echo "mmdebstrap ${t_strap} s, image $((SECONDS - started)) s, ${size_mb} MiB" > "$dir/build-time"
log "built $image in $((SECONDS - started)) s (mmdebstrap ${t_strap} s)"
echo "$image"
