#!/usr/bin/env bash
# Builds the WebAssembly decoder: wasm/build.sh [BUILD_DIR] (default build-wasm) ->
# BUILD_DIR/dist/{bonestream.mjs, bonestream_core.mjs, bonestream_core.wasm}.
# Debian's emscripten (3.1.6) ships its system libraries prebuilt in a frozen cache
# (/usr/share/emscripten/cache), so nothing is compiled into a cache and no root-owned
# state is written; its JS optimizer needs Debian's node modules (acorn) on NODE_PATH.
# Exit 77 (a skip for ctest) when emcmake is missing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-build-wasm}"
if ! command -v emcmake >/dev/null 2>&1; then
  echo "wasm/build.sh: SKIP: emcmake not found (Debian package emscripten; make deps installs it)" >&2
  exit 77
fi
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
if [ ! -f "$out/CMakeCache.txt" ]; then
  emcmake cmake -S "$here" -B "$out" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
fi
cmake --build "$out" -j "${JOBS:-2}"
ls -l "$out/dist"
