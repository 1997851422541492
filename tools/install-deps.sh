#!/usr/bin/env bash
# Installs every Debian package accelcal needs to build, test and run its demo.
# Idempotent and non-interactive: packages already present are not re-fetched.
# Usage: tools/install-deps.sh [--vm]   (--vm adds what the QEMU real-kernel tests need)
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libceres-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libtomlplusplus-dev libcli11-dev libfmt-dev libspdlog-dev
  libgpiod-dev gpiod libsystemd-dev systemd liburing-dev
  i2c-tools libi2c-dev
  python3 hyperfine
  help2man pandoc   # the manual pages (man/): from --help and docs/configuration.md
  # accelcal-mqtt (tools/mqtt) and its tests: the client library, a real broker and
  # subscriber, openssl for test certificates, and the real gpsd clients it serves.
  libmosquitto-dev mosquitto mosquitto-clients openssl gpsd-clients python3-gps
  python3-matplotlib chromium   # the report (docs/report.md) and its browser test
  # The libFuzzer harnesses (fuzz/, tools/ci/fuzz.sh): clang, and its fuzzer and sanitizer
  # runtimes (libclang-rt-dev is only a Recommends of clang's, not installed below).
  clang libclang-rt-dev
)
if [[ "${1:-}" == "--vm" ]]; then
  packages+=(qemu-system-x86 linux-image-amd64 linux-headers-amd64 linux-source-6.1
             busybox-static cpio xz-utils kmod)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
