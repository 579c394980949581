#!/usr/bin/env bash
# make player: player/serve.sh WASM_DIST SITE_DIR BIN_DIR — bundles the page into SITE_DIR,
# makes a sample (Testwuson.glb from ../shared/data with its own clip, encoded by bap_encode)
# in SITE_DIR/data when the shared data is there, and serves SITE_DIR on 127.0.0.1:$PORT
# (default 8080; 0 = a free port) until Ctrl-C. Prints the URL to open.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dist="$1" site="$2" bin="$3"
[ -d "$here/node_modules/three" ] && [ -d "$here/node_modules/mqtt" ] || (cd "$here" && npm ci --no-audit --no-fund --silent)
node "$here/build.mjs" "$dist" "$site"
mkdir -p "$site/data"
model="$here/../../shared/data/gltf/Testwuson.glb"
query=""
if [ -f "$model" ] && [ -x "$bin/bap_encode" ]; then
  cp "$model" "$site/data/Testwuson.glb"
  "$bin/bap_encode" -q "$model" -o "$site/data/Testwuson.bba"
  query="?model=data/Testwuson.glb&stream=data/Testwuson.bba"
  # the same clip as MP4 and as DASH, and a VREng .bap as .fba on the H-Anim body
  "$bin/bap_encode" -q "$model" -o "$site/data/Testwuson.mp4" || true
  [ -x "$bin/bba_package" ] && "$bin/bba_package" -q "$site/data/Testwuson.bba" -o "$site/data/Testwuson_dash" || true
  bap="$here/../../shared/data/bap/hi.bap"
  [ -f "$bap" ] && "$bin/bap_encode" -q "$bap" -o "$site/data/hi.fba" || true
  [ -f "$bap" ] && "$bin/bap_encode" -q "$bap" -o "$site/data/hi.mp4" || true
  # a model resting in another registration than its clip's skeleton (sb_pose's rebasing):
  # animation_with_skeleton.glb through .bt (its bind pose as rest) and back, with its own clip
  aws="$here/../../shared/data/gltf/animation_with_skeleton.glb"
  if [ -f "$aws" ] && [ -x "$bin/sb_convert" ]; then
    "$bin/bap_encode" -q "$aws" -o "$site/data/aws.bba" && "$bin/sb_convert" -q "$aws" -o "$site/data/aws_bind.bt" &&
      "$bin/sb_convert" -q "$site/data/aws_bind.bt" -o "$site/data/aws_bind.glb" || true
  fi
fi
port="${PORT:-8080}"
echo "player: serving $site on 127.0.0.1:$port; open the URL below (or drop a .glb and a .bba on the page); Ctrl-C stops"
node --input-type=module -e "
import { serve } from '$here/serve.mjs';
const s = await serve('$site', '$site/data', $port);
const base = 'http://127.0.0.1:' + s.address().port + '/';
console.log('  ' + base + '$query');
if ('$query') {
  console.log('  MP4:  ' + base + '?model=data/Testwuson.glb&stream=data/Testwuson.mp4');
  console.log('  DASH: ' + base + '?model=data/Testwuson.glb&stream=data/Testwuson_dash/stream.mpd');
  console.log('  FBA:  ' + base + '?stream=data/hi.fba   (the H-Anim body; an MP4 FBA track: data/hi.mp4)');
  console.log('  another registration (rebased): ' + base + '?model=data/aws_bind.glb&stream=data/aws.bba');
}
"
