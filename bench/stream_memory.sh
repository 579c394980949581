#!/usr/bin/env bash
# Peak RSS of bap_encode and bba_decode on a 10-minute 120 fps clip (issue 9: <= 150 MB each).
# The clip is data/cmu_01_01.bvh (600 frames at 120 fps) with its rows repeated to 72 000
# frames, made at run time in the output folder (never committed).
#   bash bench/stream_memory.sh [build/bin]      (make bench-memory)
set -euo pipefail
BIN=${1:-build/bin}
here=$(cd "$(dirname "$0")" && pwd)
out=${BENCH_OUT:-$here/../build/bench-output}/memory
mkdir -p "$out"
src="$here/../data/cmu_01_01.bvh"
frames=72000
long="$out/long_10min.bvh"
awk -v total="$frames" '
  /^Frames:/ { print "Frames: " total; next }
  header && /^Frame Time:/ { print; in_motion = 1; next }
  /^MOTION/ { header = 1 }
  in_motion { rows[n++] = $0; next }
  { print }
  END { for (i = 0; i < total; ++i) print rows[i % n] }' "$src" > "$long"
measure() {  # label, command...
  local label=$1
  shift
  /usr/bin/time -f "%M %e" -o "$out/time.txt" "$@" > /dev/null 2> "$out/stderr.txt" || { cat "$out/stderr.txt" >&2; return 1; }
  read -r kb secs < "$out/time.txt"
  printf '| %s | %d MB | %s s |\n' "$label" $((kb / 1024)) "$secs"
}
# STREAM_MEMORY_ONLY=bap: the .bap rows alone
if [ "${STREAM_MEMORY_ONLY:-}" != bap ]; then
echo "| run (72 000 frames, $(du -m "$long" | cut -f1) MB of BVH) | peak RSS | wall |"
echo "|---|---|---|"
measure "bap_encode long.bvh -o long.bba" "$BIN/bap_encode" "$long" -o "$out/long.bba" -y -q
measure "bap_encode long.bvh -o long.bba --latency low" "$BIN/bap_encode" "$long" -o "$out/low.bba" --latency low -y -q
measure "bap_encode long.bvh -o long.bba --latency normal" "$BIN/bap_encode" "$long" -o "$out/normal.bba" --latency normal -y -q
measure "bap_encode long.bvh -o long.bba --mode dct --q 16" "$BIN/bap_encode" "$long" -o "$out/dct.bba" --mode dct --q 16 -y -q
measure "cat long.bvh \| bap_encode - -o - (whole clip)" sh -c "cat '$long' | '$BIN/bap_encode' - -o - -q > '$out/pipe.bba'"
measure "bba_decode long.bba -o long.bvh" "$BIN/bba_decode" "$out/long.bba" -o "$out/long_out.bvh" -y -q
measure "bba_decode long.bba -o long.json" "$BIN/bba_decode" "$out/long.bba" -o "$out/long_out.json" -y -q
measure "bba_decode - -o - (pipe)" sh -c "cat '$out/long.bba' | '$BIN/bba_decode' - -o - --format bvh -q > '$out/pipe_out.bvh'"
fi
# .bap text input (issue 9 item 7): data/cmu_01_01_walk.bap's 120 frames repeated to 72 000,
# renumbered 0..71999, declared at 120 fps (made here, never committed). The .bap is read
# frame by frame (codec::BapTextReader) into the frame-by-frame FBA encoder
# (codec::FbaStreamEncoder: one intra run held; without --intra-period the clip's one mask
# makes that the whole clip, 4 bytes a masked BAP a frame) or, as H-Anim joint rotations,
# into the BBA streaming encoder (two passes, plus one for the BAPs the file sets).
bap="$out/long_10min.bap"
awk -v total="$frames" '
  /^#/ { next }
  !hdr { print $1, "long_10min", 120, total; hdr = 1; next }
  { lines[n++] = $0 }
  END { for (i = 0; i < total; ++i) { m = lines[(2 * i) % n]; v = lines[(2 * i + 1) % n]; sub(/^[^ ]+/, i, v); print m; print v } }' \
  "$here/../data/cmu_01_01_walk.bap" > "$bap"
echo
echo "| run (72 000 frames, $(du -m "$bap" | cut -f1) MB of .bap) | peak RSS | wall |"
echo "|---|---|---|"
measure "bap_encode long.bap -o long.fba" "$BIN/bap_encode" "$bap" -o "$out/long.fba" -y -q
measure "bap_encode long.bap -o long.bba" "$BIN/bap_encode" "$bap" -o "$out/long_bap.bba" -y -q
measure "bap_encode long.bap -o long.fba --intra-period 120" "$BIN/bap_encode" "$bap" -o "$out/long_i120.fba" --intra-period 120 -y -q
measure "bap_encode - -o long.fba < long.bap" sh -c "'$BIN/bap_encode' - -o '$out/pipe.fba' -y -q < '$bap'"
measure "bap_encode long.bap -o long.fba --mode dct --q 4" "$BIN/bap_encode" "$bap" -o "$out/long_dct.fba" --mode dct --q 4 -y -q
measure "cat long.bap \| bap_encode - -o - --format bba --latency low" sh -c "cat '$bap' | '$BIN/bap_encode' - -o - --format bba --latency low -q > '$out/pipe_bap.bba'"
