#!/bin/busybox sh
# /init of the boot test's initramfs: load the block, ext4 and 9p modules, mount the Debian image
# (/dev/vda) read-write as the root, the host's modules of the running kernel read-only at
# /lib/modules/<version> (the image has no kernel package) and the test share at
# /mnt/accelcal-boot, then hand over to systemd as PID 1.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev

say() { echo "accelcal-boot-init: $*" > /dev/console; }
die() { say "FAIL: $*"; poweroff -f; }

while read -r m; do
  insmod "/lib/modules/$m.ko" || die "insmod $m failed"
done < /modules.list

n=0
until [ -b /dev/vda ]; do
  n=$((n + 1)); [ $n -lt 100 ] || die "no /dev/vda (the image drive)"
  sleep 0.1
done
mkdir -p /newroot
mount -t ext4 -o rw /dev/vda /newroot || die "cannot mount /dev/vda (ext4) as the root"
[ -x /newroot/lib/systemd/systemd ] || die "the image has no /lib/systemd/systemd"
opts=trans=virtio,version=9p2000.L,msize=262144
mkdir -p /newroot/mnt/accelcal-boot
n=0
until mount -t 9p -o $opts accelcal /newroot/mnt/accelcal-boot 2>/dev/null; do
  n=$((n + 1)); [ $n -lt 50 ] || die "cannot mount the test share (mount_tag accelcal)"
  sleep 0.1
done
kver=$(uname -r)
mkdir -p "/newroot/lib/modules/$kver"
mount -t 9p -o $opts,ro,cache=loose modules "/newroot/lib/modules/$kver" \
  || die "cannot mount the host's modules (mount_tag modules)"
say "root /dev/vda, modules of $kver and the test share mounted; starting systemd"
mount --move /dev /newroot/dev || die "move /dev"
umount /sys
umount /proc
exec switch_root /newroot /lib/systemd/systemd
