#!/usr/bin/env bash
# WASM vs native decode speed on the same streams (bench/RESULTS.md "WebAssembly decoder"):
#   wasm/bench/run.sh [BUILD_DIR] [WASM_BUILD_DIR]   (defaults build, build-wasm)
# Encodes data/cmu_01_01.bvh (600 frames, 31 bones) in predictive and DCT mode with bap_encode,
# then decodes both with build/bin/capi_decode_bench (native, C API) and under node with the
# WASM build (decode_bench.mjs).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)" src="$(cd "$here/../.." && pwd)"
build="${1:-build}" wasm="${2:-build-wasm}"
cmake --build "$build" -j2 --target bap_encode capi_decode_bench >/dev/null
bash "$src/wasm/build.sh" "$wasm" >/dev/null
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$build/bin/bap_encode" -q "$src/data/cmu_01_01.bvh" -o "$work/cmu_predictive.bba"
"$build/bin/bap_encode" -q --mode dct "$src/data/cmu_01_01.bvh" -o "$work/cmu_dct.bba"
"$build/bin/capi_decode_bench" --benchmark_min_time=1 "$work/cmu_predictive.bba" "$work/cmu_dct.bba"
node "$here/decode_bench.mjs" "$wasm/dist" "$work/cmu_predictive.bba" "$work/cmu_dct.bba"
