#!/usr/bin/env bash
# The libFuzzer harnesses (fuzz/): builds only them, with clang, ASan and UBSan, in their own
# build directory; runs the regression corpus (fuzz/corpus/<harness>/: the seeds and every input
# a past report came from) once through each, then fuzzes each for a fixed time. Any crash,
# sanitizer report, leak or escaped exception fails the stage; the input that found it is kept
# in the artifact directory (printed) to be added to fuzz/corpus/<harness>/ with the fix.
# Harnesses run ACCELCAL_JOBS (2) at a time, each on one core.
#
# Usage: tools/ci/fuzz.sh [--build-dir DIR] [--seconds N] [--regression-only]
#   ACCELCAL_FUZZ_SECONDS  seconds per harness (default 60)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$here/build-fuzz
seconds=${ACCELCAL_FUZZ_SECONDS:-60}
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
# clang's fuzzer runtime is a separate package (libclang-rt-dev): say so instead of a link error.
[[ -e $(clang++ --print-runtime-dir)/libclang_rt.fuzzer-$(uname -m).a ]] ||
  { echo "fuzz: FAIL: clang's libFuzzer runtime missing (libclang-rt-dev, tools/install-deps.sh)" >&2; exit 1; }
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
rm -rf "$artifacts" && mkdir -p "$artifacts"

# One harness: the regression corpus (each file once), then a fixed time from a fresh working
# corpus seeded from the repository's (which stays as it is). Its result is a file, so harnesses
# can run side by side.
run_harness() {
  local h=$1 corpus=$here/fuzz/corpus/${1#fuzz_} work=$build/work/$1
  if ! "$build/fuzz/$h" -rss_limit_mb=2048 -timeout=10 "$corpus"/* >"$artifacts/$h.regression.log" 2>&1; then
    { tail -40 "$artifacts/$h.regression.log"; echo "fuzz: $h: FAIL on the regression corpus"; } >"$artifacts/$h.result"
    return
  fi
  if ((regression_only)); then
    echo "fuzz: $h: $(ls "$corpus" | wc -l) regression inputs, no report" >"$artifacts/$h.result"
    return
  fi
  rm -rf "$work" && mkdir -p "$work"
  if ! "$build/fuzz/$h" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=8192 \
      -print_final_stats=1 -artifact_prefix="$artifacts/$h-" "$work" "$corpus" \
      >"$artifacts/$h.log" 2>&1; then
    { tail -60 "$artifacts/$h.log"; echo "fuzz: $h: FAIL (input in $artifacts/$h-*)"; } >"$artifacts/$h.result"
    return
  fi
  local runs rate
  runs=$(awk '/stat::number_of_executed_units/ { print $2 }' "$artifacts/$h.log")
  rate=$(awk '/stat::average_exec_per_sec/ { print $2 }' "$artifacts/$h.log")
  echo "fuzz: $h: ${runs:-?} inputs in $seconds s (${rate:-?}/s), $(ls "$work" | wc -l) corpus entries, no report" \
    >"$artifacts/$h.result"
}

# As many harnesses at a time as there are jobs (each is one process on one core).
parallel=${ACCELCAL_JOBS:-2}
fuzz_start=$SECONDS
for h in "${harnesses[@]}"; do
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  run_harness "$h" &
done
wait
failed=()
for h in "${harnesses[@]}"; do
  cat "$artifacts/$h.result"
  grep -q "FAIL" "$artifacts/$h.result" && failed+=("$h")
done
echo "fuzz: ran in $((SECONDS - fuzz_start)) s, $parallel at a time; done in $((SECONDS - start)) s"
if ((${#failed[@]})); then
  echo "fuzz: FAIL: ${failed[*]} (inputs in $artifacts)" >&2
  exit 1
fi
