#!/usr/bin/env bash
# The QEMU real-kernel harness: boots Debian's own kernel under qemu-system-x86_64 (TCG, no KVM
# needed) with a tiny busybox initramfs that mounts this machine's root read-only over 9p,
# chroots into it and runs one scenario script against real i2c-dev (i2c-stub) and GPIO
# character devices (gpio-sim, built out of tree by build-gpio-sim.sh).
#
# Usage: run-vm.sh --build-dir DIR [--name NAME] [--timeout SECONDS] SCENARIO [ARGS...]
# Exit status: the scenario's own status; 1 when a harness step breaks; 77 (ctest's skip code)
# ONLY when QEMU itself cannot start on this machine.
#
# Environment: ACCELCAL_VM_CACHE (default ${XDG_CACHE_HOME:-~/.cache}/accelcal) holds the built
# module and initramfs; ACCELCAL_VM_MEMORY (MiB, default 1536); ACCELCAL_VM_SMP (default 2).
# Extra variables named ACCELCAL_* are passed into the guest's scenario environment.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
build_dir=""
name=""
timeout_s=420
while (($#)); do
  case $1 in
    --build-dir) build_dir=$(cd "$2" && pwd); shift 2 ;;
    --name) name=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --) shift; break ;;
    -*) echo "run-vm: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
(($# >= 1)) || { echo "usage: run-vm.sh --build-dir DIR [--name NAME] SCENARIO [ARGS...]" >&2; exit 2; }
[[ -n $build_dir ]] || { echo "run-vm: --build-dir is required" >&2; exit 2; }
scenario=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
shift
[[ -f $scenario ]] || { echo "run-vm: FAIL: scenario $scenario not found" >&2; exit 1; }
[[ -n $name ]] || name=$(basename "$scenario" .sh)

fail() { echo "run-vm[$name]: FAIL: $*" >&2; exit 1; }
log() { echo "run-vm[$name]: $*" >&2; }
now() { date +%s.%N; }
elapsed() { awk -v s="$1" -v e="$(now)" 'BEGIN { printf "%.1f", e - s }'; }

# --- what the harness needs -------------------------------------------------------------
source "$here/host-lib.sh"
vm_host_packages qemu-system-x86_64 busybox cpio modinfo i2cget gpioinfo
for tool in qemu-system-x86_64 cpio modinfo i2cget gpioinfo; do
  command -v "$tool" >/dev/null 2>&1 || fail "$tool missing after installing the VM packages"
done
vm_static_busybox
vm_kernel
vm_qemu_or_skip "run-vm[$name]" "the real-kernel tests"

# --- cached artifacts: gpio-sim module and initramfs ------------------------------------
cache=${ACCELCAL_VM_CACHE:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/accelcal}
mkdir -p "$cache"
t0=$(now)
gpio_sim_ko=$("$here/build-gpio-sim.sh" "$kver" "$cache") || fail "building gpio-sim failed (see above)"
log "gpio-sim module ready in $(elapsed "$t0") s: $gpio_sim_ko"

initramfs=$("$here/make-initramfs.sh" "$kver" "$cache") || fail "building the initramfs failed (see above)"

# --- the job the guest runs ----------------------------------------------------------------
# The results directory is the one writable host path inside the guest: a second 9p share
# mounted over the same path in the chroot, so the scenario writes where the host reads.
results=$build_dir/vm-results/$name
rm -rf "$results"
mkdir -p "$results"
job=$results/job.sh
# What the guest's /init reads from the share (paths in files, so spaces are fine): where the
# share is on the host, and the host folders to keep visible over the guest's /tmp tmpfs.
printf '%s\n' "$results" > "$results/results-path"
printf '%s\n' "$source_dir" "$build_dir" "$cache" "$(dirname "$gpio_sim_ko")" > "$results/keep-paths"
case $results in *$'\n'*) fail "the build directory's path contains a newline" ;; esac
{
  echo "#!/bin/sh"
  echo "export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
  echo "export HOME=/tmp LANG=C.UTF-8"
  printf 'export ACCELCAL_SOURCE_DIR=%q\n' "$source_dir"
  printf 'export ACCELCAL_BUILD_DIR=%q\n' "$build_dir"
  printf 'export ACCELCAL_VM_RESULTS=%q\n' "$results"
  printf 'export ACCELCAL_GPIO_SIM_KO=%q\n' "$gpio_sim_ko"
  printf 'export ACCELCAL_VM_LIB=%q\n' "$here/guest-lib.sh"
  while IFS='=' read -r var value; do
    case $var in
      ACCELCAL_SOURCE_DIR | ACCELCAL_BUILD_DIR | ACCELCAL_VM_RESULTS | ACCELCAL_GPIO_SIM_KO) ;;
      ACCELCAL_*) printf 'export %s=%q\n' "$var" "$value" ;;
    esac
  done < <(env)
  printf 'cd %q\n' "$results"
  printf '%q' "$scenario"
  for arg in "$@"; do printf ' %q' "$arg"; done
  echo
} > "$job"
chmod +x "$job"

console=$results/console.log
status_file=$results/exit-status
log "booting $kernel under QEMU (TCG, -smp ${ACCELCAL_VM_SMP:-2}, ${ACCELCAL_VM_MEMORY:-1536} MiB)"
t_boot=$(now)
set +e
timeout --foreground -k 10 "$timeout_s" qemu-system-x86_64 \
  -machine q35,accel=tcg -cpu max -smp "${ACCELCAL_VM_SMP:-2}" -m "${ACCELCAL_VM_MEMORY:-1536}" \
  -nodefaults -no-reboot -display none -monitor none \
  -chardev stdio,id=console,signal=off -serial chardev:console \
  -kernel "$kernel" -initrd "$initramfs" \
  -append "console=ttyS0 quiet loglevel=4 panic=-1 rdinit=/init" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs "local,path=$results,mount_tag=results,security_model=none,multidevs=remap" \
  < /dev/null 2>&1 | tee "$console" | sed -u "s/^/[vm:$name] /" >&2
qemu_status=${PIPESTATUS[0]}
set -e
log "QEMU exited with $qemu_status after $(elapsed "$t_boot") s"
((qemu_status == 124 || qemu_status == 137)) && fail "timed out after $timeout_s s (console: $console)"

if [[ ! -f $status_file ]]; then
  fail "the guest wrote no exit status (kernel or initramfs step broke; console: $console)"
fi
status=$(cat "$status_file")
[[ $status =~ ^[0-9]+$ ]] || fail "unreadable exit status '$status' in $status_file"
# A scenario never skips: only the QEMU probe above may.
((status == 77)) && fail "scenario exited 77; scenarios must pass or fail, not skip"
[[ -f $results/timings ]] && sed "s/^/run-vm[$name]: guest timing: /" "$results/timings" >&2
if ((status == 0)); then
  log "PASS"
else
  log "scenario FAILED with status $status (console: $console)"
fi
exit "$status"
