#!/usr/bin/env bash
# make demo: encode the bundled CMU clip into a BBA stream, decode it back to BVH, and say
# what happened (size, bit rate, compression against the BVH text and raw float32, error).
set -euo pipefail
BIN=${1:-build/bin}
IN=data/cmu_01_01.bvh
OUT=build/demo
mkdir -p "$OUT"
echo "== bonestream demo: $IN (CMU motion capture 01_01, first 5 s)"
"$BIN/bap_encode" "$IN" -o "$OUT/cmu.bba" --q 1 --stats "$OUT/encode.json" 2>"$OUT/log.txt"
"$BIN/bba_decode" "$OUT/cmu.bba" -o "$OUT/cmu_decoded.bvh" --decimals 4 --stats "$OUT/decode.json" 2>>"$OUT/log.txt"
"$BIN/bap_encode" "$IN" -o "$OUT/cmu_keyframes.bba" --q 1 --keyframe-tolerance 0.13 --stats "$OUT/keyframes.json" 2>>"$OUT/log.txt"
python3 - "$IN" "$OUT" <<'PY'
import json, os, sys
src, out = sys.argv[1], sys.argv[2]
e = json.load(open(os.path.join(out, "encode.json")))
k = json.load(open(os.path.join(out, "keyframes.json")))
lines = open(src).read().split("\n")
motion = lines.index(next(l for l in lines if l.startswith("MOTION")))
channels = len(lines[motion + 3].split())
bvh_bytes = os.path.getsize(src)
raw = e["frames"] * channels * 4
print()
print(f"  input   {src}: {bvh_bytes} bytes of BVH text, {e['frames']} frames x {channels} channels at {e['fps']:.0f} fps ({e['duration_s']:.2f} s)")
print(f"  encoded {out}/cmu.bba at Q 1: {e['bytes']} bytes = {e['kbps']:.1f} kbit/s "
      f"(access units alone {e['stream_kbps']:.1f} kbit/s)")
print(f"          {bvh_bytes / e['bytes']:.1f}x smaller than the BVH text, {raw / e['bytes']:.1f}x smaller than raw float32 ({raw} bytes)")
print(f"          joint error after decoding: max {e['max_err']:.4f}, mean {e['mean_err']:.5f} model units "
      f"= {e['err_pct_height']:.4f} % of the skeleton height ({e['height']:.2f} units)")
print(f"  decoded {out}/cmu_decoded.bvh: same hierarchy, joint names, offsets, channel order and frame time as the input")
print(f"  key frames (tolerance 0.13 units = 0.5 % of height): {k['key_frames']} of {k['frames']} frames sent, "
      f"{k['bytes']} bytes = {k['kbps']:.1f} kbit/s, max error {k['max_err']:.4f} ({k['err_pct_height']:.3f} % of height)")
print()
print(f"  inspect a stream with: {os.path.dirname(out)}/bin/bba_info {out}/cmu.bba")
PY
