#!/usr/bin/env bash
# ctest player_browser_test: builds the WASM decoder (BUILD_DIR/wasm) and the page
# (BUILD_DIR/player-site), then drives it in headless chromium (browser_test.mjs) on
# Testwuson.glb (../shared/data/gltf) and its own clip. Artifacts (player.png, the clip, sb_pose's
# outputs): BUILD_DIR/player-test/. Exit 77: a prerequisite is missing.
set -uo pipefail
build="$(cd "$1" && pwd)" src="$(cd "$2" && pwd)"
skip() { echo "player_browser_test: SKIP: $*"; exit 77; }
command -v node >/dev/null || skip "node not found (Debian package nodejs)"
chromium="${BONESTREAM_CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || skip "$chromium not found (Debian package chromium; make deps installs it)"
[ -d "$src/player/node_modules/playwright-core" ] && [ -d "$src/player/node_modules/three" ] && [ -d "$src/player/node_modules/mqtt" ] && [ -d "$src/player/node_modules/mp4box" ] ||
  skip "player/node_modules is missing (npm ci in player/; make deps runs it)"
model="$src/../shared/data/gltf/Testwuson.glb"
[ -f "$model" ] || skip "$model not found (the shared data folder)"
bash "$src/wasm/build.sh" "$build/wasm" >"$build/wasm.log" 2>&1
rc=$?
if [ $rc -eq 77 ]; then cat "$build/wasm.log"; exit 77; fi
[ $rc -eq 0 ] || { tail -30 "$build/wasm.log"; echo "player_browser_test: the WASM build failed"; exit 1; }
node "$src/player/build.mjs" "$build/wasm/dist" "$build/player-site" || exit 1
exec node "$src/player/test/browser_test.mjs" "$build/player-site" "$build/wasm/dist" "$build/bin" "$build/player-test" "$model" "$src/../shared/data/bap/hi.bap"
