#!/usr/bin/env bash
# Fuzzes the model loader → decompose → one evaluation with libFuzzer, ASan and UBSan, in a
# separate clang build whose libraries are instrumented too.
#   tests/fuzz/run.sh [SECONDS=60] [BUILD_DIR=build/fuzz]
# Seeds: samples/*.yaml and tests/bad/*. New interesting inputs go to BUILD_DIR/fuzz/corpus,
# failing inputs to BUILD_DIR/fuzz/artifacts, their paths printed (add each, minimised, to
# tests/bad/fuzz-*.yaml: docs/testing.md).
# DYAD_FUZZ_FLAGS adds libFuzzer flags (a later flag wins: DYAD_FUZZ_FLAGS=-rss_limit_mb=1
# fails at once with an out-of-memory report, which shows the failure path).
# Exit: 0 no failure, 1 a failing input was found, 77 clang is not installed (skip).
set -euo pipefail
seconds=${1:-60}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${2:-$root/build/fuzz}

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz: clang++ not found (apt-get install -y clang libclang-rt-14-dev); skipped"
  exit 77
fi
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DDYAD_BUILD_SAMPLES=OFF -DDYAD_BUILD_BENCHMARKS=OFF -DDYAD_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j2 --target fuzz_model

work=$build/fuzz
mkdir -p "$work/corpus" "$work/artifacts"
touch "$work/started"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
set +e
"$build/tests/fuzz/fuzz_model" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -dict="$root/tests/fuzz/model.dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 \
  ${DYAD_FUZZ_FLAGS:-} "$work/corpus" "$root/samples" "$root/tests/bad"
status=$?
set -e
if [ $status -ne 0 ]; then
  echo "fuzz: failure found (libFuzzer exit $status); the failing input(s):"
  find "$work/artifacts" -type f -newer "$work/started" -printf '  %p\n'
  echo "fuzz: reproduce with $build/tests/fuzz/fuzz_model FILE; minimise and add to tests/bad as docs/testing.md says"
  exit 1
fi
echo "fuzz: no crash in $seconds s"
