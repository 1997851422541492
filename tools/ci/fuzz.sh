#!/usr/bin/env bash
# The libFuzzer harnesses (fuzz/): builds only them, with clang, ASan and UBSan, in their own
# build directory; runs the regression corpus (fuzz/corpus/<harness>/: the seeds and every input
# a past report came from) once through each, then fuzzes each for a fixed time. Any crash,
# sanitizer report, leak or escaped exception fails the stage; the input that found it is kept
# in the artifact directory (printed) to be added to fuzz/corpus/<harness>/ with the fix.
#
# Usage: tools/ci/fuzz.sh [--build-dir DIR] [--seconds N] [--regression-only]
#   ACCELCAL_FUZZ_SECONDS  seconds per harness (default 30)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$here/build-fuzz
seconds=${ACCELCAL_FUZZ_SECONDS:-30}
regression_only=0
while (($#)); do
  case $1 in
    --build-dir) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --regression-only) regression_only=1; shift ;;
    *) echo "fuzz: unknown argument $1" >&2; exit 2 ;;
  esac
done
harnesses=(fuzz_command fuzz_decode fuzz_samples fuzz_calibration fuzz_config)

command -v clang++ >/dev/null || { echo "fuzz: FAIL: clang++ missing (tools/install-deps.sh)" >&2; exit 1; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$SECONDS
mkdir -p "$build"
# -fsanitize=fuzzer-no-link instruments the libraries too; only the harnesses link libFuzzer.
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" -DACCELCAL_WERROR=ON -DACCELCAL_FUZZ=ON \
  -DACCELCAL_BUILD_TESTS=OFF -DACCELCAL_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -fno-omit-frame-pointer" \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
nice cmake --build "$build" -j"${ACCELCAL_JOBS:-2}" --target fuzzers
echo "fuzz: built ${#harnesses[@]} harnesses in $((SECONDS - start)) s"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
artifacts=$build/artifacts
mkdir -p "$artifacts"
failed=()
for h in "${harnesses[@]}"; do
  corpus=$here/fuzz/corpus/${h#fuzz_}
  # The regression corpus: each file once.
  if ! "$build/fuzz/$h" -rss_limit_mb=2048 -timeout=10 "$corpus"/* >"$artifacts/$h.regression.log" 2>&1; then
    tail -40 "$artifacts/$h.regression.log"
    failed+=("$h (regression corpus)")
    continue
  fi
  ((regression_only)) && continue
  # A fresh working corpus seeded from the repository's (which stays as it is).
  work=$build/work/$h
  rm -rf "$work" && mkdir -p "$work"
  if ! "$build/fuzz/$h" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=8192 \
      -print_final_stats=1 -artifact_prefix="$artifacts/$h-" "$work" "$corpus" \
      >"$artifacts/$h.log" 2>&1; then
    tail -60 "$artifacts/$h.log"
    failed+=("$h")
    continue
  fi
  runs=$(awk '/stat::number_of_executed_units/ { print $2 }' "$artifacts/$h.log")
  echo "fuzz: $h: ${runs:-?} inputs in ${seconds} s, corpus $(ls "$work" | wc -l) new, no report"
done
echo "fuzz: done in $((SECONDS - start)) s"
if ((${#failed[@]})); then
  echo "fuzz: FAIL: ${failed[*]} (inputs in $artifacts)" >&2
  exit 1
fi
