#!/bin/sh
# Rate-distortion of the FBA (BAP) codec over bap_quant on the VREng BAP files.
# Two mask modes: per-frame (each frame its own mask) and union (--union-mask).
# Usage: bench/fba_rd.sh BUILD_DIR [OUT.md]   (BUILD_DIR/bin/bap_encode must exist)
# Prints a markdown table: per file and Q, bytes, kbit/s at the file's fps, bits per
# frame, the rate at 10 fps for the same bits per frame, intra frames, max / mean error
# (BAP units: 1e-5 rad) and the MSE of eq. 5 in rad^2.
set -eu
BUILD=${1:?usage: fba_rd.sh BUILD_DIR [OUT.md]}
OUT=${2:-/dev/stdout}
DATA=$(dirname "$0")/../../shared/data/bap
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
FILES="vreng-2025/hi.bap vreng-2025/bye.bap vreng-2025/nak.bap bof.bap clap.bap ask.bap rightarm.bap"
QS="1 2 3 4 6 8 12 16 20 24 31"
for mode in per-frame union; do
  flag=""; [ "$mode" = union ] && flag="--union-mask"
  for f in $FILES; do
    for q in $QS; do
      name=$(echo "$f" | tr '/' '_').$mode.$q
      if "$BUILD/bin/bap_encode" "$DATA/$f" -o "$TMP/$name.fba" --q "$q" $flag --stats "$TMP/$name.json" 2>"$TMP/err" ; then :; else
        printf '{"q":%s,"error":"%s"}\n' "$q" "$(tail -1 "$TMP/err" | sed 's/.*: //' | tr '"' "'")" > "$TMP/$name.json"
      fi
      printf '%s %s %s\n' "$mode" "$f" "$TMP/$name.json" >> "$TMP/list"
    done
  done
done
python3 - "$TMP/list" > "$OUT" <<'PY'
import json, sys
rows = [l.split() for l in open(sys.argv[1])]
print("| masks | file | fps | frames | Q | bytes | kbit/s | bits/frame | kbit/s at 10 fps | intra | max err | mean err | MSE (rad²) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for mode, f, path in rows:
    s = json.load(open(path))
    if "error" in s:
        print(f"| {mode} | {f} | | | {s['q']} | refused: {s['error'][:90]} | | | | | | | |")
        continue
    bpf = s["bytes"] * 8 / s["frames"]
    print(f"| {mode} | {f} | {s['fps']:g} | {s['frames']} | {s['q']} | {s['bytes']} | {s['kbps']:.2f} | {bpf:.0f} | {bpf*10/1000:.2f} | "
          f"{s['intra_frames']} | {s['max_err']:.0f} | {s['mean_err']:.1f} | {s['mse']*1e-10:.2e} |")
PY
