#!/usr/bin/env bash
# Issue 15, item 2 (encoder levers): where the bits go at the two operating points, before and
# after the intra refresh by rate, the finer key-frame shares, key frames on the decoded motion
# and the per-bone refinement
# (conformance/SPEC.md §7.2), and the held-out check (the halves of CMU 01_01 at 30 fps, the
# glTF clips). "before" is a bap_encode built from the commit before these levers (give its
# path; skipped when absent), "after" the one in BIN_DIR. Writes bench/results-rate.md.
#
# usage: bash bench/rate_levers_study.sh [BIN_DIR] [BEFORE_BAP_ENCODE]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
bin=${1:-$root/build/bin}
before=${2:-}
shared=${BONESTREAM_SHARED_DATA:-$root/../shared/data}
[ -x "$bin/bap_encode" ] && [ -x "$bin/bba_info" ] || { echo "rate_levers_study: $bin/bap_encode, bba_info not found (build first)" >&2; exit 1; }
command -v jq >/dev/null || { echo "rate_levers_study: jq not found" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$here/bvh_cut.sh"  # bvh_cut


# One row: bits of the intra units, of the predicted ones, the rest of the file (container
# records, header, model), from bba_info --frames and the --stats JSON.
rows=()
run() {  # label binary-name binary file target
  local label=$1 which=$2 exe=$3 file=$4 target=$5
  if ! "$exe" "$file" -o "$work/o.bba" --max-error "$target" --stats "$work/s.json" 2>"$work/err"; then
    rows+=("$label	$target	$which	failed: $(tr '\n' ' ' < "$work/err")")
    return
  fi
  local split
  split=$("$bin/bba_info" "$work/o.bba" --frames | awk '
    /^  frame +[0-9]+ (intra|predicted)/ { b=$0; sub(/ bits.*/,"",b); sub(/.*, +/,"",b); if ($3=="intra") {ib+=b; ni++} else pb+=b }
    /intra every/ { p=$0; sub(/.*intra every /,"",p); sub(/ frames.*/,"",p) }
    END { printf "%d\t%d\t%d\t%s", ib, pb, ni, p }')
  rows+=("$(jq -r --arg c "$label" --arg t "$target" --arg w "$which" --arg sp "$split" '
    ($sp | split("\t")) as $s | ($s[0] | tonumber) as $ib | ($s[1] | tonumber) as $pb | (.bytes * 8) as $all |
    [$c, $t, $w, (.kbps * 100 | round / 100), (.stream_kbps * 100 | round / 100),
     ($ib / $all * 1000 | round / 10), ($pb / $all * 1000 | round / 10), (($all - $ib - $pb) / $all * 1000 | round / 10),
     $s[3], $s[2], "\(.key_frames)/\(.frames)", (.max_err * 1e5 | round / 1e5), (.err_pct_height * 1e4 | round / 1e4)] | @tsv' "$work/s.json")")
  echo "rate_levers_study: $label $target $which" >&2
}
both() {  # label file target
  [ -n "$before" ] && [ -x "$before" ] && run "$1" before "$before" "$2" "$3"
  run "$1" after "$bin/bap_encode" "$2" "$3"
}

cmu=$shared/bvh/01_01.bvh
bvh_cut "$cmu" 4 0 1000000 > "$work/cmu30.bvh"
n30=$(bvh_frames "$work/cmu30.bvh")
half=$((n30 / 2 * 4))
bvh_cut "$cmu" 4 0 "$half" > "$work/cmu30_a.bvh"
bvh_cut "$cmu" 4 "$half" 1000000 > "$work/cmu30_b.bvh"
both "CMU 01_01, 120 fps" "$cmu" 0.0112
both "CMU 01_01, 30 fps" "$work/cmu30.bvh" 0.5%
both "CMU 01_01, 30 fps, 1st half" "$work/cmu30_a.bvh" 0.5%
both "CMU 01_01, 30 fps, 2nd half (held out)" "$work/cmu30_b.bvh" 0.5%
for g in "$shared"/gltf/*.glb; do
  both "$(basename "$g") (held out)" "$g" 0.5%
done
{
  echo "# Encoder levers of issue 15 item 2: where the bits go, before and after"
  echo
  echo "Made by \`bash bench/rate_levers_study.sh\` on $(uname -n) ($(nproc) cores), $(date -u '+%Y-%m-%d %H:%M UTC'),"
  echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown). Each row: \`bap_encode IN --max-error E\`"
  echo "(lever allocation and the search of conformance/SPEC.md §7.2; \"after\" adds the intra period"
  echo "sized by rate, key-frame shares 5E/8 and 3E/4, key frames on the decoded motion and the per-bone"
  echo "refinement). Shares of the file's"
  echo "bits: intra units, predicted units, the rest (container records: ~5 bytes per unit, header,"
  echo "skeleton model record). Error: world joints, End Sites included, max over frames."
  echo
  echo "| clip | target | encoder | file kbit/s | units kbit/s | intra % | predicted % | container+model % | intra period | intra units | frames sent | max error | % of height |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for r in "${rows[@]}"; do echo "| ${r//	/ | } |"; done
} > "$here/results-rate.md"
cat "$here/results-rate.md"
