#!/bin/sh
# Smoke scenario: the real kernel's i2c-dev on i2c-stub answers i2cset/i2cget, and the
# out-of-tree gpio-sim gives a /dev/gpiochip whose line follows a simulated button press.
set -eu
. "$ACCELCAL_VM_LIB"

vm_i2c_stub
i2cset -y 0 0x68 0x75 0x68 b
got=$(i2cget -y 0 0x68 0x75 b)
[ "$got" = "0x68" ] || vm_fail "i2cget read $got from WHO_AM_I, wrote 0x68"
i2cset -y 0 0x68 0x3b 0x1234 w
got=$(i2cget -y 0 0x68 0x3b w)
[ "$got" = "0x1234" ] || vm_fail "word read $got, wrote 0x1234"
echo "smoke: i2c-stub at 0x68 on /dev/i2c-0 reads back what was written"

vm_gpio_sim 8
gpioinfo "$VM_GPIOCHIP"
gpiodetect
# With pull-up the input reads 1, after a pull-down 0: the simulated button works.
vm_button_release 3
v=$(gpioget "$VM_GPIOCHIP" 3)
[ "$v" = "1" ] || vm_fail "line 3 reads $v with pull-up"
vm_button_hold 3
v=$(gpioget "$VM_GPIOCHIP" 3)
[ "$v" = "0" ] || vm_fail "line 3 reads $v with pull-down"
echo "smoke: gpio-sim line 3 follows the simulated button"
