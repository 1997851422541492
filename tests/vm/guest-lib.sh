# Helpers for scenario scripts running inside the test VM (sourced, POSIX sh).
# vm_i2c_stub            load i2c-dev and i2c-stub (chip at 0x68): /dev/i2c-0
# vm_i2c_stub_unload     rmmod i2c-stub (the sensor "falls off the bus")
# vm_gpio_sim N          load gpio-sim, create chip0/bank0 with N lines; sets VM_GPIOCHIP
#                        (/dev/gpiochipK) and VM_GPIO_SYSFS (the sim's sysfs directory)
# vm_button_hold K / vm_button_release K   pull line K down / up (a button to ground)
# vm_press K [SECONDS]   hold line K for SECONDS (default 0.2) and release
# vm_fail MESSAGE        print and exit 1

vm_fail() { echo "SCENARIO FAIL: $*" >&2; exit 1; }

vm_i2c_stub() {
  modprobe i2c-dev || vm_fail "modprobe i2c-dev"
  modprobe i2c-stub chip_addr=0x68 || vm_fail "modprobe i2c-stub chip_addr=0x68"
  [ -c /dev/i2c-0 ] || vm_fail "/dev/i2c-0 did not appear after loading i2c-stub"
}

vm_i2c_stub_unload() { rmmod i2c-stub || vm_fail "rmmod i2c-stub"; }

vm_gpio_sim() {
  lines=${1:-8}
  modprobe configfs || vm_fail "modprobe configfs"
  mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config \
    || vm_fail "mount configfs"
  if [ ! -d /sys/kernel/config/gpio-sim ]; then
    insmod "$ACCELCAL_GPIO_SIM_KO" || vm_fail "insmod $ACCELCAL_GPIO_SIM_KO"
  fi
  cfg=/sys/kernel/config/gpio-sim/chip0
  mkdir "$cfg" "$cfg/bank0" || vm_fail "create $cfg/bank0"
  echo "$lines" > "$cfg/bank0/num_lines" || vm_fail "set num_lines"
  echo 1 > "$cfg/live" || vm_fail "set live"
  dev=$(cat "$cfg/dev_name")
  name=$(cat "$cfg/bank0/chip_name")
  VM_GPIOCHIP=/dev/$name
  VM_GPIO_SYSFS=/sys/devices/platform/$dev/$name
  n=0
  while [ ! -c "$VM_GPIOCHIP" ]; do
    n=$((n + 1)); [ $n -lt 50 ] || vm_fail "$VM_GPIOCHIP did not appear"
    sleep 0.1
  done
  export VM_GPIOCHIP VM_GPIO_SYSFS
  echo "gpio-sim: $VM_GPIOCHIP with $lines lines ($VM_GPIO_SYSFS)"
}

vm_button_hold() { echo pull-down > "$VM_GPIO_SYSFS/sim_gpio$1/pull" || vm_fail "pull-down line $1"; }
vm_button_release() { echo pull-up > "$VM_GPIO_SYSFS/sim_gpio$1/pull" || vm_fail "pull-up line $1"; }
vm_press() {
  vm_button_hold "$1"
  sleep "${2:-0.2}"
  vm_button_release "$1"
}
