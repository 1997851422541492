#!/usr/bin/env bash
# Installs the build's C++ interface (component dev: headers, static libraries, CMake package)
# into a temporary prefix, builds client/ against it with find_package(accelcal) as a user's
# project would, and runs the client.
# Usage: check-client.sh BUILD_DIR CXX_COMPILER GENERATOR
set -euo pipefail
build=$1 cxx=$2 generator=$3
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/accelcal-client-XXXXXX)
trap 'rm -rf "$work"' EXIT

cmake --install "$build" --prefix "$work/prefix" --component dev >"$work/install.log" 2>&1 ||
  { cat "$work/install.log"; echo "cmake --install --component dev failed"; exit 1; }
find "$work/prefix" -name accelcalConfig.cmake | grep -q . ||
  { echo "no accelcalConfig.cmake installed"; find "$work/prefix"; exit 1; }
# Only the installed prefix (and the system's packages) may satisfy find_package: the build
# tree's package registry and source tree are not searched.
cmake -S "$here/client" -B "$work/build" -G "$generator" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
cmake --build "$work/build"
"$work/build/client"
