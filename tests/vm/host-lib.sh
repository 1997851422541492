# Host-side steps shared by the QEMU harnesses (tests/vm/run-vm.sh, tests/boot/run-boot.sh):
# the VM packages, the static busybox, the kernel to boot, and the one reason to skip.
# Sourced after the caller has defined log() and fail(); sets nothing else but what it names.

# vm_host_packages TOOL...: installs the VM packages (tools/install-deps.sh --vm) when a TOOL
# or the kernel source is missing.
vm_host_packages() {
  local tool need_install=0
  for tool in "$@"; do
    command -v "$tool" >/dev/null 2>&1 || need_install=1
  done
  [[ -f /usr/src/linux-source-6.1.tar.xz ]] || need_install=1
  if ((need_install)); then
    log "installing the VM packages (tools/install-deps.sh --vm)"
    "$source_dir/tools/install-deps.sh" --vm >&2 || fail "tools/install-deps.sh --vm failed"
  fi
}

# vm_static_busybox: sets busybox to the static busybox's path (the initramfs has no libc).
vm_static_busybox() {
  busybox=$(command -v busybox) || fail "busybox missing"
  file "$busybox" 2>/dev/null | grep -q 'statically linked' ||
    [[ $(dpkg-query -W -f='${Status}' busybox-static 2>/dev/null) == *"ok installed" ]] ||
    fail "$busybox is not the static busybox (install busybox-static)"
}

# vm_kernel: sets kver and kernel to the newest installed kernel that has both its modules and
# its headers (gpio-sim is built against them).
vm_kernel() {
  local image v
  kver=""
  for image in $(ls /boot/vmlinuz-* 2>/dev/null | sort -V); do
    v=${image#/boot/vmlinuz-}
    [[ -f /lib/modules/$v/modules.dep && -f /lib/modules/$v/build/Makefile ]] && kver=$v
  done
  [[ -n $kver ]] ||
    fail "no /boot/vmlinuz-* with matching /lib/modules/*/build (install linux-image-amd64 linux-headers-amd64)"
  kernel=/boot/vmlinuz-$kver
}

# vm_qemu_or_skip PREFIX WHAT [QEMU]: exits 77 (ctest's skip), loudly, when QEMU (default
# qemu-system-x86_64) cannot start on this machine at all; the only reason a QEMU test skips
# instead of failing.
vm_qemu_or_skip() {
  local prefix=$1 what=$2 qemu=${3:-qemu-system-x86_64} probe
  if ! probe=$(echo quit | timeout 60 "$qemu" -machine none -nodefaults -display none \
    -monitor stdio 2>&1); then
    cat >&2 <<MSG
$prefix: ############################################################################
$prefix: SKIPPED: $qemu cannot start on this machine, so $what
$prefix: did NOT run. QEMU said:
$(echo "$probe" | sed "s/^/$prefix:   /")
$prefix: ############################################################################
MSG
    exit 77
  fi
}
