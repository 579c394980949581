#!/usr/bin/env bash
# Installs the Debian packages bonestream builds with (DESIGN.md §2), only those missing.
# Works as root and through sudo; does nothing when everything is there.
set -euo pipefail
PACKAGES=(cmake make g++ libglm-dev libtinygltf-dev libdraco-dev zlib1g-dev nlohmann-json3-dev
          libcli11-dev libgtest-dev libbenchmark-dev libtinyxml2-dev)
if [ "${1:-}" = "--extra" ]; then
  # fuzzing and plotting: only `make fuzz` and `make bench` need these
  PACKAGES+=(clang libclang-rt-14-dev gnuplot-nox)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
