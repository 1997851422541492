#!/usr/bin/env bash
# The units and the daemon must agree on where the socket and the calibrations are: the
# socket unit creates the socket, StateDirectory= makes the only writable directory, and
# accelctl looks for the socket where the daemon's configuration says.
# Usage: check-paths.sh ACCELCALD CONFIG SOCKET_PATH STATE_DIR
set -euo pipefail
daemon=$1 config=$2 socket=$3 state=$4
out=$("$daemon" --config "$config" --check-config 2>&1) || { echo "$out"; exit 1; }
echo "$out"
echo "units: socket $socket, state directory $state"
[[ "$out" == *"socket $socket,"* ]] ||
  { echo "accelcald's [socket] path is not the socket unit's ListenStream=$socket"; exit 1; }
[[ "$out" == *"state directory $state"* ]] ||
  { echo "accelcald's [calibration] state_directory is not StateDirectory= ($state)"; exit 1; }
