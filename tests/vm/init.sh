#!/bin/busybox sh
# /init of the accelcal test initramfs: load virtio and 9p, mount the host's root read-only,
# give it fresh proc/sys/dev/tmp, run the results share's job.sh in a chroot, write its exit
# status to the writable results share and power off.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev

say() { echo "accelcal-init: $*" > /dev/console; }
die() { say "FAIL: $*"; echo "ACCELCAL-VM-EXIT=1" > /dev/console; poweroff -f; }

t_start=$(cut -d' ' -f1 /proc/uptime)
for m in virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci \
         netfs fscache 9pnet 9pnet_virtio 9p; do
  insmod "/lib/modules/$m.ko" || die "insmod $m failed"
done

root=/host
mkdir -p $root /results /hosttmp
# 9p needs a moment after virtio_pci binds; retry briefly.
n=0
until mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot $root 2>/dev/null; do
  n=$((n + 1)); [ $n -lt 50 ] || die "cannot mount the host root over 9p (mount_tag hostroot)"
  sleep 0.1
done
# The results share says where it lives on the host (results-path) and which host folders the
# scenario needs (keep-paths, one per line): paths travel in files, not on the kernel command
# line, so they may contain spaces.
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 results /results \
  || die "cannot mount the results share"
[ -f /results/results-path ] || die "the results share has no results-path"
results=$(cat /results/results-path)
job="$results/job.sh"
mount -t proc proc $root/proc || die "mount proc"
mount -t sysfs sys $root/sys || die "mount sysfs"
mount -t devtmpfs dev $root/dev || die "mount devtmpfs"
mkdir -p $root/dev/pts $root/dev/shm
mount -t devpts devpts $root/dev/pts
# Scratch space: the scenario writes here, never into the (read-only) build tree. A checkout
# under /tmp (a user's first try is often a clone there) would be hidden by the new tmpfs:
# the host's /tmp stays reachable at /hosttmp and the folders the scenario needs are bound
# back over the tmpfs at their own paths.
mount --bind $root/tmp /hosttmp || die "bind the host's /tmp"
mount -t tmpfs -o mode=1777 scratch $root/tmp || die "mount tmpfs on /tmp"
mount -t tmpfs -o mode=755 run $root/run || die "mount tmpfs on /run"
mount -t tmpfs -o mode=1777 shm $root/dev/shm
while IFS= read -r keep; do
  case $keep in
    /tmp/*)
      mkdir -p "$root$keep" && mount --bind "/hosttmp${keep#/tmp}" "$root$keep" \
        || die "bind $keep over the guest's /tmp"
      ;;
  esac
done < /results/keep-paths
# Last, over everything: the one writable host folder, at the path the scenario knows.
mkdir -p "$root$results" 2>/dev/null
mount --bind /results "$root$results" || die "bind the results share over $results"
t_ready=$(cut -d' ' -f1 /proc/uptime)
echo "guest init (modules + mounts) took $(awk -v a="$t_start" -v b="$t_ready" 'BEGIN{printf "%.2f", b-a}') s; kernel uptime at job start $t_ready s" \
  > "$root$results/timings"

say "running $job"
chroot $root /bin/sh -c 'exec "$0"' "$job" < /dev/console > /dev/console 2>&1
status=$?
t_end=$(cut -d' ' -f1 /proc/uptime)
echo "scenario took $(awk -v a="$t_ready" -v b="$t_end" 'BEGIN{printf "%.2f", b-a}') s" >> "$root$results/timings"
echo "$status" > "$root$results/exit-status"
sync
say "scenario exited with $status"
echo "ACCELCAL-VM-EXIT=$status" > /dev/console
umount "$root$results" 2>/dev/null
umount /results 2>/dev/null
poweroff -f
