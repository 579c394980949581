#!/usr/bin/env bash
# ctest wasm_conformance_test: builds the WASM decoder into WASM_BUILD_DIR, then decodes every
# conformance stream with it under node (conformance_test.mjs). Exit 77: a prerequisite is missing.
set -uo pipefail
build="$1" src="$2"
command -v node >/dev/null || { echo "wasm_conformance_test: SKIP: node not found (Debian package nodejs)"; exit 77; }
bash "$src/wasm/build.sh" "$build" >"$build.log" 2>&1
rc=$?
if [ $rc -eq 77 ]; then cat "$build.log"; exit 77; fi
if [ $rc -ne 0 ]; then tail -30 "$build.log"; echo "wasm_conformance_test: the WASM build failed (log: $build.log)"; exit 1; fi
exec node "$src/wasm/test/conformance_test.mjs" "$build/dist" "$src/conformance/streams"
