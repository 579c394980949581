#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/*_fuzzer.cpp) with clang in build-fuzz/ and runs each for
# FUZZ_SECONDS (default 60), seeded from conformance/streams, conformance/negative, tests/data,
# data/, ../shared/data and the kept regression inputs. Crashes, leaks, timeouts and OOMs are
# written to fuzz/regression/<target>/ (keep them: tests/fuzz_regression_test.cpp replays them).
#
#   bash scripts/fuzz.sh                  # every target, 60 s each   (make fuzz)
#   FUZZ_SECONDS=10 bash scripts/fuzz.sh  # smoke run                 (make fuzz-smoke)
#   FUZZ_TARGETS="bba fba" bash scripts/fuzz.sh
# Exit status 1 when any target found a new failing input.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECONDS_EACH=${FUZZ_SECONDS:-60}
BUILD=${FUZZ_BUILD:-build-fuzz}
TARGETS=${FUZZ_TARGETS:-"bba fba bvh bap_text gltf sb_text sbm mp4 rans"}
# ASan's quarantine of freed memory (256 MiB by default) grows the process past the 2 GiB
# -rss_limit_mb below on long runs of inputs that allocate a lot and free it (the mp4 target:
# 1.5 GiB after 30 s, then an "out-of-memory" at exit with no input at fault); 64 MiB keeps
# use-after-free detection for recent frees and the mp4 target at ~0.3 GiB.
export ASAN_OPTIONS=${ASAN_OPTIONS:-quarantine_size_mb=64}
SHARED="$ROOT/../shared/data"

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBONESTREAM_FUZZ=ON \
    -DBONESTREAM_WERROR=OFF -DBONESTREAM_BENCH=OFF >/dev/null || exit 2
fi
build_targets=()
for t in $TARGETS; do build_targets+=("${t}_fuzzer"); done
cmake --build "$BUILD" --target "${build_targets[@]}" -j "${FUZZ_BUILD_JOBS:-2}" || exit 2

# seed files per target (copied into a scratch corpus so that the checked-in files stay as they are)
seeds() {
  case "$1" in
    bba) ls conformance/streams/*.bba conformance/negative/*.bba data/*.bba 2>/dev/null ;;
    fba) ls conformance/streams/*.fba conformance/negative/*.fba data/*.fba 2>/dev/null ;;
    bvh) ls tests/data/*.bvh tests/data/*/*.bvh data/*.bvh 2>/dev/null; ls "$SHARED"/bvh/*.bvh 2>/dev/null | head -5 ;;
    bap_text) ls data/*.bap 2>/dev/null; ls "$SHARED"/bap/*.bap 2>/dev/null | head -20; ls "$SHARED"/fap/*.fap 2>/dev/null | head -5 ;;
    gltf) ls tests/data/*.gl* tests/data/*/*.gl* data/*.gl* 2>/dev/null; ls "$SHARED"/gltf/* 2>/dev/null | head -10 ;;
    sb_text) ls tests/data/scenes/* data/*.bt data/*.wrl 2>/dev/null ;;
    sbm) ls tests/data/*.sbm tests/data/*/*.sbm data/*.sbm 2>/dev/null ;;
    mp4) ls conformance/streams/*.mp4 conformance/negative/*.mp4 2>/dev/null ;;
    rans) ls conformance/streams/*rans*.bba conformance/negative/*rans*.bba 2>/dev/null ;;
  esac
}

status=0
run_one() {
  local t=$1
  local corpus="$BUILD/corpus/$t" artifacts="$ROOT/fuzz/regression/$t"
  mkdir -p "$corpus" "$artifacts"
  while read -r f; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 204800 ] && cp -f "$f" "$corpus/seed_$(basename "$f")"
  done < <(seeds "$t")
  local log="$BUILD/fuzz-$t.log"
  local before after
  before=$(find "$artifacts" -type f | wc -l)
  "$BUILD/bin/${t}_fuzzer" "$corpus" "$artifacts" -max_total_time="$SECONDS_EACH" -max_len=262144 \
    -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -artifact_prefix="$artifacts/" -print_final_stats=1 \
    >"$log" 2>&1
  local rc=$?
  after=$(find "$artifacts" -type f | wc -l)
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ $rc -ne 0 ] || [ "$after" -gt "$before" ]; then
    echo "fuzz $t: FAILED (exit $rc, $((after - before)) new input(s) in fuzz/regression/$t; log $log)"
    grep -m3 -E 'ERROR|SUMMARY' "$log" | sed 's/^/    /'
    return 1
  fi
  echo "fuzz $t: ok (${SECONDS_EACH}s, ${execs:-?} runs)"
  return 0
}

for t in $TARGETS; do run_one "$t" || status=1; done
exit $status
