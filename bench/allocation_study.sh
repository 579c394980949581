#!/usr/bin/env bash
# Error-targeted encoding (issue 15, item 1): `bap_encode --max-error E` with uniform steps
# and with the lever allocation (conformance/SPEC.md §7.2), on every BVH in ../shared/data/bvh
# at its own rate and decimated to 30 fps, and on the glTF clips of ../shared/data/gltf (not
# used for tuning). Targets: ACL's default max error on CMU 01_01 (0.0112 model units, the
# figure issue 15 measured) and 0.5 % of the skeleton height. Writes bench/results-allocation.md.
#
# usage: bash bench/allocation_study.sh [BIN_DIR]     (default: build/bin)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
bin=${1:-$root/build/bin}
shared=${BONESTREAM_SHARED_DATA:-$root/../shared/data}
[ -x "$bin/bap_encode" ] || { echo "allocation_study: $bin/bap_encode not found (build first)" >&2; exit 1; }
command -v jq >/dev/null || { echo "allocation_study: jq not found (apt-get install jq)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$here/bvh_cut.sh"  # bvh_decimate


rows=()
run() {  # clip-label file target
  local label=$1 file=$2 target=$3
  for alloc in uniform lever; do
    if "$bin/bap_encode" "$file" -o "$work/o.bba" --max-error "$target" --allocation "$alloc" --stats "$work/s.json" -q 2>"$work/err"; then
      rows+=("$(jq -r --arg c "$label" --arg t "$target" --arg a "$alloc" '[$c, $t, $a, (.kbps * 100 | round / 100), (.max_err * 1e5 | round / 1e5), (.err_pct_height * 1e4 | round / 1e4), .key_frames, .frames] | @tsv' "$work/s.json")")
    else
      rows+=("$label	$target	$alloc	failed: $(tr '\n' ' ' < "$work/err")")
    fi
    echo "allocation_study: $label $target $alloc" >&2
  done
}
shopt -s nullglob
for bvh in "$shared"/bvh/*.bvh; do
  name=$(basename "$bvh" .bvh)
  run "$name" "$bvh" 0.0112
  run "$name" "$bvh" 0.5%
  bvh_decimate "$bvh" > "$work/${name}_30.bvh"
  run "${name}@30fps" "$work/${name}_30.bvh" 0.5%
done
for g in "$shared"/gltf/*.glb; do
  run "$(basename "$g")" "$g" 0.5%
done
{
  echo "# Error-targeted encoding: uniform steps vs lever allocation"
  echo
  echo "Made by \`bash bench/allocation_study.sh\` on $(uname -n) ($(nproc) cores), $(date -u '+%Y-%m-%d %H:%M UTC'),"
  echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown). Each row is \`bap_encode IN --max-error E"
  echo "--allocation A\`: the search of conformance/SPEC.md §7.2 (step scale, prediction order, key-frame"
  echo "tolerance); kbit/s of the whole .bba file; max error by the metric of §7.2 (world joints, End"
  echo "Sites included, max over frames, model units)."
  echo
  echo "| clip | target | allocation | file kbit/s | max error | % of height | frames sent | frames |"
  echo "|---|---|---|---|---|---|---|---|"
  for r in "${rows[@]}"; do echo "| ${r//	/ | } |"; done
} > "$here/results-allocation.md"
cat "$here/results-allocation.md"
