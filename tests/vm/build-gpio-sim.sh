#!/usr/bin/env bash
# Builds Debian's missing gpio-sim driver out of tree, with the IRQ simulator it needs linked
# into the same module, against the installed headers of KERNEL_VERSION. Debian 12 builds
# neither CONFIG_GPIO_SIM nor CONFIG_IRQ_SIM, so both come from linux-source-6.1.
#
# Usage: build-gpio-sim.sh KERNEL_VERSION CACHE_DIR
# Prints the path of the built gpio-sim.ko on stdout (everything else goes to stderr). The module
# is cached under CACHE_DIR keyed by kernel version, source package version and this script's
# hash, so a second run costs nothing.
set -euo pipefail

kver=$1
cache=$2
source_tarball=/usr/src/linux-source-6.1.tar.xz
headers=/lib/modules/$kver/build

die() { echo "build-gpio-sim: FAIL: $*" >&2; exit 1; }
[[ -f $source_tarball ]] || die "$source_tarball missing (apt-get install linux-source-6.1)"
[[ -f $headers/Makefile ]] || die "$headers missing (apt-get install linux-headers-$kver)"

src_version=$(dpkg-query -W -f='${Version}' linux-source-6.1 2>/dev/null || echo unknown)
script_hash=$(sha256sum "$0" | cut -c1-12)
out=$cache/gpio-sim/$kver-$src_version-$script_hash
if [[ -f $out/gpio-sim.ko ]]; then
  echo "build-gpio-sim: cached $out/gpio-sim.ko" >&2
  echo "$out/gpio-sim.ko"
  exit 0
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/gpio-sim-build.XXXXXX")
trap 'rm -rf "$work"' EXIT
start=$(date +%s.%N)

tar -xJf "$source_tarball" -C "$work" --strip-components=1 \
  linux-source-6.1/drivers/gpio/gpio-sim.c linux-source-6.1/drivers/gpio/gpiolib.h \
  linux-source-6.1/kernel/irq/irq_sim.c || die "cannot extract gpio-sim sources from $source_tarball"

mod=$work/module
mkdir -p "$mod"
# The module object is named gpio-sim.o, so the C file gets another name.
cp "$work/drivers/gpio/gpio-sim.c" "$mod/gpio_sim_main.c"
cp "$work/drivers/gpio/gpiolib.h" "$mod/gpiolib.h"
# irq_to_desc() is not exported to modules; generic_handle_irq() does the same lookup inside.
grep -q 'handle_simple_irq(irq_to_desc(irqnum))' "$work/kernel/irq/irq_sim.c" \
  || die "irq_sim.c no longer calls handle_simple_irq(irq_to_desc(irqnum)); update the patch"
sed 's/handle_simple_irq(irq_to_desc(irqnum))/generic_handle_irq(irqnum)/' \
  "$work/kernel/irq/irq_sim.c" > "$mod/irq_sim.c"
cat > "$mod/Kbuild" <<'KBUILD'
obj-m := gpio-sim.o
gpio-sim-y := gpio_sim_main.o irq_sim.o
KBUILD

make -C "$headers" M="$mod" -j"$(nproc)" modules >&2 || die "kernel module build failed"
[[ -f $mod/gpio-sim.ko ]] || die "make succeeded but produced no gpio-sim.ko"

mkdir -p "$out"
cp "$mod/gpio-sim.ko" "$out/gpio-sim.ko.tmp"
mv "$out/gpio-sim.ko.tmp" "$out/gpio-sim.ko"
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" -v f="$out/gpio-sim.ko" \
  'BEGIN { printf "build-gpio-sim: built %s in %.1f s\n", f, e - s }' >&2
echo "$out/gpio-sim.ko"
