#!/usr/bin/env bash
# bonestream beside ACL (issue 15, item 4): the same clips, both codecs at equal max world
# joint error, sizes, decode speed in one process, and rate–distortion curves on the same axes.
# ACL is built from its public sources OUTSIDE this tree (bench/acl_compare/README.md):
#
#   ACL_DIR=/path/to/acl [RTM_DIR=/path/to/rtm] bash bench/acl_compare.sh [BUILD_DIR]
#
# BUILD_DIR (default: build) is (re)configured with -DBONESTREAM_ACL_DIR / -DBONESTREAM_RTM_DIR
# and only acl_compare and bap_encode are built. Writes bench/acl_compare.tsv (the table rows),
# bench/acl_rd.tsv (the curves), bench/acl_rd_plot.png (gnuplot) and bench/results-acl.md.
# Knobs: ACL_RD_PRECISIONS (ACL precisions of the curves), ACL_SKIP_RD=1 (table only, keep the
# curves' TSV), ACL_ROUNDS (decode rounds),
# BONESTREAM_SHARED_DATA (default ../shared/data).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build}
shared=${BONESTREAM_SHARED_DATA:-$root/../shared/data}
: "${ACL_DIR:?set ACL_DIR to an ACL checkout (github.com/nfrechette/acl), see bench/acl_compare/README.md}"
RTM_DIR=${RTM_DIR:-$ACL_DIR/external/rtm}
precisions=${ACL_RD_PRECISIONS:-"0.0025 0.005 0.01 0.02 0.05 0.1 0.2"}
rounds=${ACL_ROUNDS:-15}
for tool in jq gnuplot awk cmake; do
  command -v $tool >/dev/null || { echo "acl_compare: $tool not found" >&2; exit 1; }
done

cmake -S "$root" -B "$build" -DBONESTREAM_ACL_DIR="$ACL_DIR" -DBONESTREAM_RTM_DIR="$RTM_DIR" >/dev/null
cmake --build "$build" -j2 --target acl_compare bap_encode >/dev/null
bin=$build/bin
acl_commit=$(git -C "$ACL_DIR" describe --tags --always 2>/dev/null || echo unknown)
acl_sha=$(git -C "$ACL_DIR" rev-parse HEAD 2>/dev/null || echo unknown)
rtm_commit=$(git -C "$RTM_DIR" describe --tags --always 2>/dev/null || echo unknown)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# bvh_decimate, bvh_second_half
source "$here/bvh_cut.sh"

cmu=$shared/bvh/01_01.bvh
[ -f "$cmu" ] || { echo "acl_compare: $cmu not found" >&2; exit 1; }
bvh_decimate "$cmu" > "$work/01_01_30fps.bvh"
bvh_second_half "$cmu" > "$work/01_01_2nd_half.bvh"
bvh_decimate "$work/01_01_2nd_half.bvh" > "$work/01_01_2nd_half_30fps.bvh"

tsv=$here/acl_compare.tsv
printf 'clip\ttarget\tcoder\tframes\tfps\theight\tacl_shell\tacl_precision\tacl_kbps\tacl_max_err\tacl_max_err_no_end_sites\tbs_kbps\tbs_kbps_no_model\tbs_stream_kbps\tbs_max_err\tsize_ratio\tacl_warm_Mbs\tacl_cold_Mbs\tbs_warm_Mbs\tdecode_ratio\n' > "$tsv.new"

# row LABEL FILE TARGET CODER [extra bap_encode args]: TARGET "acl" = ACL's default settings, then
# bonestream at ACL's measured max error; otherwise both codecs searched to TARGET (E or E%).
row() {
  local label=$1 file=$2 target=$3 coder=$4
  shift 4
  # the coder column: "rans, linear" for --interpolation linear
  local shown=$coder
  [[ " $* " == *" --interpolation linear "* ]] && shown="$coder, linear"
  local acl_args=() bs_target
  if [ "$target" = acl ]; then
    "$bin/acl_compare" "$file" --rounds 1 --cold-samples 0 --json "$work/a.json"
    bs_target=$(jq -r '.acl.error.max_err' "$work/a.json")
  else
    # ACL's default shell distance (3 "cm") and the same default scaled to the skeleton (3/180 of
    # its height, as on a 180 cm human): the smaller ACL file is kept (glTF units are metres).
    "$bin/acl_compare" "$file" --max-error "$target" --rounds 1 --cold-samples 0 --json "$work/a.json"
    local scaled k1 k2
    scaled=$(jq -r '.height * 3 / 180' "$work/a.json")
    "$bin/acl_compare" "$file" --max-error "$target" --shell-distance "$scaled" --rounds 1 --cold-samples 0 --json "$work/a2.json"
    k1=$(jq -r '.acl.bytes' "$work/a.json")
    k2=$(jq -r '.acl.bytes' "$work/a2.json")
    acl_args=(--max-error "$target")
    [ "$k2" -lt "$k1" ] && acl_args+=(--shell-distance "$scaled")
    bs_target=$target
  fi
  echo "acl_compare: $label: bap_encode --max-error $bs_target --entropy-coder $coder $*" >&2
  "$bin/bap_encode" "$file" -o "$work/b.bba" --max-error "$bs_target" --entropy-coder "$coder" "$@" -q
  "$bin/acl_compare" "$file" "${acl_args[@]}" --bba "$work/b.bba" --rounds "$rounds" --json "$work/c.json"
  cp "$work/c.json" "$work/row-$label-$shown.json"
  jq -r --arg l "$label" --arg t "$target" --arg c "$shown" '[$l, $t, $c, .frames, .fps, .height, .acl.shell_distance, .acl.precision, .acl.kbps, .acl.error.max_err,
      .acl.error.max_err_no_end_sites, .bonestream.kbps, .bonestream.kbps_no_model, .bonestream.stream_kbps, .bonestream.error.max_err, .size_ratio_file,
      .acl.decode_warm.bone_samples_per_s_median / 1e6, .acl.decode_cold_bone_samples_per_s / 1e6,
      .bonestream.decode_warm.bone_samples_per_s_median / 1e6, .decode_ratio_median] | @tsv' "$work/c.json" >> "$tsv.new"
}

row "CMU 01_01 120fps" "$cmu" acl fba
row "CMU 01_01 120fps" "$cmu" acl rans
row "CMU 01_01 120fps" "$cmu" acl rans --interpolation linear
row "CMU 01_01 30fps" "$work/01_01_30fps.bvh" 0.5% fba
row "CMU 01_01 30fps" "$work/01_01_30fps.bvh" 0.5% rans
row "CMU 01_01 30fps" "$work/01_01_30fps.bvh" 0.5% rans --interpolation linear
row "held-out: 01_01 2nd half 120fps" "$work/01_01_2nd_half.bvh" acl fba
row "held-out: 01_01 2nd half 120fps" "$work/01_01_2nd_half.bvh" acl rans --interpolation linear
row "held-out: 01_01 2nd half 30fps" "$work/01_01_2nd_half_30fps.bvh" 0.5% fba
row "held-out: 01_01 2nd half 30fps" "$work/01_01_2nd_half_30fps.bvh" 0.5% rans --interpolation linear
shopt -s nullglob
for g in "$shared"/gltf/*.glb; do
  row "held-out: $(basename "$g") 30fps" "$g" 0.5% fba
  row "held-out: $(basename "$g") 30fps" "$g" 0.5% rans --interpolation linear
done
mv "$tsv.new" "$tsv"

if [ -n "${ACL_SKIP_RD:-}" ]; then
  echo "acl_compare: ACL_SKIP_RD set: curves not redone (bench/acl_rd.tsv kept)" >&2
fi
# Rate–distortion: ACL at each precision (its default settings otherwise), bonestream searched to
# ACL's measured max error at each point (so every pair is at equal max error).
rd=$here/acl_rd.tsv
printf 'clip\tcodec\tparam\tkbps\tmax_err\terr_pct_height\n' > "$rd.new"
for spec in "01_01 120fps:$cmu" "01_01 30fps:$work/01_01_30fps.bvh"; do
  [ -n "${ACL_SKIP_RD:-}" ] && break
  label=${spec%%:*}
  file=${spec#*:}
  for p in $precisions; do
    "$bin/acl_compare" "$file" --precision "$p" --rounds 1 --cold-samples 0 --json "$work/a.json"
    e=$(jq -r '.acl.error.max_err' "$work/a.json")
    jq -r --arg l "$label" --arg p "$p" '[$l, "ACL", $p, .acl.kbps, .acl.error.max_err, .acl.error.err_pct_height] | @tsv' "$work/a.json" >> "$rd.new"
    echo "acl_compare: RD $label precision $p -> max err $e; bap_encode --max-error $e" >&2
    # bonestream's default (FBA coder, slerp) and its fast profile (rANS, linear interpolation)
    for series in "bonestream" "bonestream fast"; do
      extra=()
      [ "$series" = "bonestream fast" ] && extra=(--entropy-coder rans --interpolation linear)
      if "$bin/bap_encode" "$file" -o "$work/b.bba" --max-error "$e" "${extra[@]}" --stats "$work/s.json" -q 2>"$work/err"; then
        jq -r --arg l "$label" --arg s "$series" --arg e "$e" '[$l, $s, ("max-error " + $e), .kbps, .max_err, .err_pct_height] | @tsv' "$work/s.json" >> "$rd.new"
      else
        echo "acl_compare: bap_encode ($series) failed at $e: $(cat "$work/err")" >&2
      fi
    done
  done
done
# Grouped by clip and codec (stable: precisions stay in order), so that each curve is one run of rows.
if [ -z "${ACL_SKIP_RD:-}" ]; then
  { head -n 1 "$rd.new"; tail -n +2 "$rd.new" | LC_ALL=C sort -s -t "$(printf '\t')" -k1,1 -k2,2; } > "$rd"
fi
rm -f "$rd.new"
gnuplot -e "data='$rd'; out='$here/acl_rd_plot.png'" "$here/acl_compare/plot_acl_rd.gnuplot"

{
  echo "# bonestream beside ACL"
  echo
  echo "Made by \`ACL_DIR=... bash bench/acl_compare.sh\` on $(uname -n) ($(nproc) cores, $(uname -sr)),"
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), bonestream commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown),"
  echo "ACL $acl_commit ($acl_sha), RTM $rtm_commit; load average $(cut -d' ' -f1-3 /proc/loadavg). Program and method:"
  echo "bench/acl_compare/README.md. Error = conformance/SPEC.md §7.2 (world joint positions by bonestream's"
  echo "forward kinematics, every joint, End Sites included, max over frames, model units); kbit/s of the"
  echo "whole file (ACL: compressed_tracks::get_size(); bonestream: the .bba file; stream = access units only)"
  echo "at the clip's rate. Decode: CPU time of one thread, every frame in order, median of $rounds rounds,"
  echo "ACL and bonestream alternating in one process; bone-samples = frames × animated bones; ACL cold ="
  echo "one pose after clflush of its compressed clip and context (median wall time)."
  echo
  echo "| clip | target | coder | ACL shell, precision | ACL kbit/s | ACL max err (no End Sites) | bonestream kbit/s: file, without model record, stream | bonestream max err | size × ACL (file; without model) | ACL warm M/s | ACL cold M/s | bonestream warm M/s | decode × ACL |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  awk -F'\t' 'NR > 1 { t = ($2 == "acl") ? "ACL default" : $2
    printf "| %s | %s | %s | %.4g, %.4g | %.2f | %.4g (%.4g) | %.2f, %.2f, %.2f | %.4g | **%.3f**; %.3f | %.1f | %.1f | %.2f | %.3f |\n", $1, t, $3, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16, $13 / $9, $17, $18, $19, $20 }' "$tsv"
  echo
  echo "## Rate–distortion (acl_rd.tsv, acl_rd_plot.png)"
  echo
  echo "| clip | codec | setting | kbit/s | max err | % height |"
  echo "|---|---|---|---|---|---|"
  awk -F'\t' 'NR > 1 { printf "| %s | %s | %s | %.2f | %.4g | %.4f |\n", $1, $2, $3, $4, $5, $6 }' "$rd"
} > "$here/results-acl.md"
echo "acl_compare: wrote $tsv, $rd, $here/acl_rd_plot.png, $here/results-acl.md" >&2
