#!/usr/bin/env bash
# Installs the Debian packages bonestream builds with (DESIGN.md §2), only those missing.
# Works as root and through sudo; does nothing when everything is there.
set -euo pipefail
PACKAGES=(cmake make g++ libglm-dev libtinygltf-dev libdraco-dev zlib1g-dev nlohmann-json3-dev
          libcli11-dev libgtest-dev libbenchmark-dev libtinyxml2-dev ccache
          # transport (MP4/DASH/MQTT tools and their tests: real servers on loopback)
          libcurl4-openssl-dev libmosquitto-dev mosquitto nginx
          # browser player: the WASM build and the headless-browser tests
          emscripten chromium)
if [ "${1:-}" = "--extra" ]; then
  # fuzzing and plotting: only `make fuzz` and `make bench` need these
  PACKAGES+=(clang libclang-rt-14-dev gnuplot-nox)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
    SUDO="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The Khronos glTF validator and mp4box.js (GPAC's MP4 parser) for the tests (tests/js/package-lock.json pins them).
JS_DIR="$(cd "$(dirname "$0")/.." && pwd)/tests/js"
if ! command -v npm >/dev/null && [ "$(id -u)" -eq 0 ]; then
  # optional: only the glTF validator and mp4box.js tests need it; a failure here is not fatal
  apt-get install -y -qq --no-install-recommends npm >/dev/null 2>&1 || true
fi
if ! command -v npm >/dev/null; then
  echo "install-deps: npm is not available: the glTF validator and mp4box.js tests (gltf_validator_test, Mp4BoxJs*) will be skipped" >&2
elif [ ! -d "$JS_DIR/node_modules/gltf-validator" ] || [ ! -d "$JS_DIR/node_modules/mp4box" ]; then
  echo "install-deps: npm ci in tests/js (gltf-validator, mp4box)" >&2
  (cd "$JS_DIR" && npm ci --no-audit --no-fund --silent) ||
    echo "install-deps: npm ci failed (offline?): gltf_validator_test and the mp4box.js test will fail until it succeeds" >&2
fi
# The browser player's packages (player/package-lock.json pins three, mqtt, mp4box, esbuild, playwright-core;
# no browser is downloaded: the tests drive Debian's chromium).
PLAYER_DIR="$(cd "$(dirname "$0")/.." && pwd)/player"
if command -v npm >/dev/null && { [ ! -d "$PLAYER_DIR/node_modules/three" ] || [ ! -d "$PLAYER_DIR/node_modules/mqtt" ] || [ ! -d "$PLAYER_DIR/node_modules/mp4box" ]; }; then
  echo "install-deps: npm ci in player/ (three, mqtt, mp4box, esbuild, playwright-core)" >&2
  (cd "$PLAYER_DIR" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --silent) ||
    echo "install-deps: npm ci in player/ failed (offline?): the player tests will be skipped" >&2
fi
