#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the daemon and its integration tests
# only (targets accelcald, accelctl, test_daemon, test_daemon_units), in its own build
# directory, then those tests run: the hostile-client test (tests/daemon/test_hostile_clients)
# among them. Any sanitizer report aborts the daemon or the test, which fails the stage.
#
# Usage: tools/ci/sanitizers.sh [--build-dir DIR] [gtest arguments, e.g. --gtest_filter=...]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$here/build-asan
if [[ "${1:-}" == "--build-dir" ]]; then build=$2; shift 2; fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$SECONDS
mkdir -p "$build"
# ACCELCAL_SANITIZE (root CMakeLists.txt): every target at -O1 with frames kept, except
# lib/calib (the Ceres solver), built uninstrumented (RelWithDebInfo flags, Eigen's allocator as
# under ASan): instrumenting it too doubled the cost of the slowest compiles (docs/security.md).
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DACCELCAL_WERROR=ON \
  "${launcher[@]}" -DACCELCAL_BUILD_BENCHMARKS=OFF -DACCELCAL_SANITIZE=address,undefined \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
nice cmake --build "$build" -j"${ACCELCAL_JOBS:-2}" \
  --target accelcald accelctl test_daemon test_daemon_units
echo "sanitizers: built in $((SECONDS - start)) s"
# The daemon inherits these from the tests that start it; abort makes any report a failure
# the test sees (the daemon exits, the test's checks fail).
# Reports also go to files (one per process), so a report from a daemon the tests started
# (at any time, its exit's leak check too) fails the stage even where no test check saw it.
reports=$build/sanitizer-reports
rm -rf "$reports" && mkdir -p "$reports"
rm -f "$build"/test_daemon*.log  # an earlier run's, its retry log too: the glob below reads them
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:log_path=$reports/asan
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan
# Every test of the two programs (whatever suites they hold), test_daemon in two shards side by
# side (its tests wait on the daemon more than they compute).
shards=${ACCELCAL_JOBS:-2}
pids=()
for ((i = 0; i < shards; ++i)); do
  GTEST_TOTAL_SHARDS=$shards GTEST_SHARD_INDEX=$i "$build/tests/daemon/test_daemon" "$@" \
    >"$build/test_daemon.$i.log" 2>&1 &
  pids+=($!)
done
exits=0
"$build/tests/daemon/test_daemon_units" "$@" >"$build/test_daemon_units.log" 2>&1 || exits=1
for pid in "${pids[@]}"; do wait "$pid" || exits=1; done
# A test that failed without any sanitizer report is run once more, alone: some daemon tests
# time a closed loop (the guided operator at 20x, a level capture) and the instrumented daemon,
# 2-5x slower, with both shards side by side on 2 cores, can miss it. A sanitizer report is
# never retried: it fails the stage.
status=0
retry=()
for log in "$build"/test_daemon_units.log "$build"/test_daemon.*.log; do
  if grep -q "ERROR: AddressSanitizer\|runtime error:" "$log"; then
    status=1
    cat "$log"
  elif grep -q "FAILED" "$log"; then
    program=test_daemon
    [[ $log == */test_daemon_units.log ]] && program=test_daemon_units
    names=$(sed -n 's/^\[  FAILED  \] \([A-Za-z0-9_]*\.[A-Za-z0-9_/]*\).*/\1/p' "$log" | sort -u |
      paste -sd: -)
    if [[ -z $names ]]; then
      status=1
      cat "$log"
    else
      retry+=("$program=$names")
    fi
  else
    grep -E "^\[  PASSED  \]" "$log" | sed "s|^|sanitizers: $(basename "$log"): |"
  fi
done
if ! compgen -G "$reports/*" >/dev/null; then
  for item in "${retry[@]}"; do
    program=${item%%=*}
    names=${item#*=}
    echo "sanitizers: $program: failed without a sanitizer report, run once more alone: $names"
    if "$build/tests/daemon/$program" --gtest_filter="$names" >"$build/$program.retry.log" 2>&1 &&
      ! grep -q "ERROR: AddressSanitizer\|runtime error:" "$build/$program.retry.log"; then
      grep -E "^\[  PASSED  \]" "$build/$program.retry.log" | sed "s|^|sanitizers: $program retry: |"
    else
      status=1
      cat "$build/$program.retry.log"
    fi
  done
elif ((${#retry[@]} > 0)); then
  status=1
fi
# A program that exited non-zero with no failed test in its log (killed, crashed) fails.
((exits != 0 && ${#retry[@]} == 0)) && status=1
if compgen -G "$reports/*" >/dev/null; then
  status=1
  echo "sanitizers: FAIL: reports in $reports:" >&2
  head -60 "$reports"/* >&2
fi
echo "sanitizers: done in $((SECONDS - start)) s"
exit $status
