#!/bin/busybox sh
# /init of the accelcal test initramfs: load virtio and 9p, mount the host's root read-only,
# give it fresh proc/sys/dev/tmp, run the job named on the kernel command line in a chroot,
# write its exit status to the writable results share and power off.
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

job=""
for arg in $(cat /proc/cmdline); do
  case $arg in accelcal.job=*) job=${arg#accelcal.job=} ;; esac
done
[ -n "$job" ] || die "no accelcal.job= on the kernel command line"

root=/host
mkdir -p $root
# 9p needs a moment after virtio_pci binds; retry briefly.
n=0
until mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot $root 2>/dev/null; do
  n=$((n + 1)); [ $n -lt 50 ] || die "cannot mount the host root over 9p (mount_tag hostroot)"
  sleep 0.1
done
results=$(dirname "$job")
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 results "$root$results" \
  || die "cannot mount the results share over $results"
mount -t proc proc $root/proc || die "mount proc"
mount -t sysfs sys $root/sys || die "mount sysfs"
mount -t devtmpfs dev $root/dev || die "mount devtmpfs"
mkdir -p $root/dev/pts $root/dev/shm
mount -t devpts devpts $root/dev/pts
# Scratch space: the scenario writes here, never into the (read-only) build tree.
mount -t tmpfs -o mode=1777 scratch $root/tmp || die "mount tmpfs on /tmp"
mount -t tmpfs -o mode=755 run $root/run || die "mount tmpfs on /run"
mount -t tmpfs -o mode=1777 shm $root/dev/shm
t_ready=$(cut -d' ' -f1 /proc/uptime)
echo "guest init (modules + mounts) took $(awk -v a="$t_start" -v b="$t_ready" 'BEGIN{printf "%.2f", b-a}') s; kernel uptime at job start $t_ready s" \
  > "$root$results/timings"

say "running $job"
chroot $root /bin/sh -c "exec $job" < /dev/console > /dev/console 2>&1
status=$?
t_end=$(cut -d' ' -f1 /proc/uptime)
echo "scenario took $(awk -v a="$t_ready" -v b="$t_end" 'BEGIN{printf "%.2f", b-a}') s" >> "$root$results/timings"
echo "$status" > "$root$results/exit-status"
sync
say "scenario exited with $status"
echo "ACCELCAL-VM-EXIT=$status" > /dev/console
umount "$root$results" 2>/dev/null
poweroff -f
