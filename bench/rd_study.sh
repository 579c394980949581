#!/usr/bin/env bash
# Rate-distortion study of the two BBA coding modes (issue 4): every BVH in
# ../shared/data/bvh, Q in {1, 2, 4, 8, 16, 31}, --mode predictive and --mode dct, through the
# built bap_encode and its --stats JSON (kbps, max/mean joint error, % of height, the paper's
# eq. 5 MSE). Writes bench/rd_study.tsv (the data), bench/results-rd.md (tables + where the
# curves cross) and bench/rd_plot.png (bench/plot_rd.gnuplot, Debian's gnuplot).
#
# usage: bash bench/rd_study.sh [BIN_DIR]     (default: build/bin)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
bin=${1:-$root/build/bin}
data=${BONESTREAM_SHARED_DATA:-$root/../shared/data}/bvh
qs=${RD_QS:-"1 2 4 8 16 31"}
[ -x "$bin/bap_encode" ] || { echo "rd_study: $bin/bap_encode not found (build first)" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "rd_study: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tsv="$work/rd.tsv"
printf 'clip\tmode\tq\tstream_kbps\tmax_err\tmean_err\terr_pct_height\tmse\tframes\tfps\tbytes\tfile_kbps\n' > "$tsv"
shopt -s nullglob
clips=("$data"/*.bvh)
[ ${#clips[@]} -gt 0 ] || { echo "rd_study: no .bvh in $data" >&2; exit 1; }
for bvh in "${clips[@]}"; do
  name=$(basename "$bvh" .bvh)
  for mode in predictive dct; do
    for q in $qs; do
      echo "rd_study: $name $mode Q=$q" >&2
      "$bin/bap_encode" "$bvh" -o "$work/out.bba" --q "$q" --mode "$mode" --stats "$work/s.json" >/dev/null
      jq -r --arg clip "$name" --arg mode "$mode" --argjson q "$q" \
        '[$clip, $mode, $q, (.stream_kbps // .kbps), .max_err, .mean_err, .err_pct_height, (.mse // "nan"), .frames, .fps, .bytes, .kbps] | @tsv' \
        "$work/s.json" >> "$tsv"
    done
  done
done
cp "$tsv" "$here/rd_study.tsv"
gnuplot -e "data='$here/rd_study.tsv'; out='$here/rd_plot.png'" "$here/plot_rd.gnuplot"

# Tables and crossings. Distortion D(R) of each mode is interpolated linearly in
# (log R, log D) between measured points; a crossing is a sign change of D_dct - D_pred over
# the bit-rate range both modes cover.
{
  echo "# Rate–distortion study: predictive vs DCT mode"
  echo
  echo "Made by \`bash bench/rd_study.sh\` on $(uname -n) ($(nproc) cores, $(uname -sr)), $(date -u '+%Y-%m-%d %H:%M UTC'),"
  echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown). Encoder defaults otherwise"
  echo "(steps, intra period one second, no key-frame dropping). Errors come from bap_encode's own"
  echo "decode of the stream: world joint positions (model units) and the paper's eq. 5 MSE over the"
  echo "parameter vectors (rad for rotations, model units for translations). Bit rates: *stream* kbit/s"
  echo "counts the access units only (what a stream carries; the curves and crossings use it), *file*"
  echo "kbit/s the whole .bba file (header, model chunk, per-unit container fields, index). Plot: \`rd_plot.png\`."
  echo
  echo "Reading the tables: the same Q is not the same distortion in the two modes. Predictive mode"
  echo "quantizes the samples with step·S (S = bap_pred_scale[Q]); DCT mode quantizes the DC coefficient"
  echo "with S and the AC coefficients with S/3 (conformance/SPEC-DCT.md §3.1), so DCT at Q has less"
  echo "error than predictive at Q. Compare the modes at equal bit rate (the crossings below, computed by"
  echo "interpolating log distortion against log rate) or on the plot. At Q = 1 both reproduce the level"
  echo "grid itself, hence the identical errors. DCT mode adds up to 16 frames of latency."
  echo
  awk -F'\t' 'NR > 1 { clips[$1] = 1 } END { for (c in clips) print c }' "$tsv" | sort | while read -r clip; do
    echo "## $clip"
    echo
    echo "| mode | Q | stream kbit/s | file kbit/s | max err | mean err | max err % height | MSE (eq. 5) |"
    echo "|---|---|---|---|---|---|---|---|"
    awk -F'\t' -v c="$clip" 'NR > 1 && $1 == c { printf "| %s | %d | %.2f | %.2f | %.4g | %.4g | %.4f | %.4g |\n", $2, $3, $4, $12, $5, $6, $7, $8 }' "$tsv"
    echo
    for col in 8:MSE 6:mean\ joint\ error 5:max\ joint\ error; do
      idx=${col%%:*}
      label=${col#*:}
      awk -F'\t' -v c="$clip" -v col="$idx" -v label="$label" '
        NR > 1 && $1 == c && $(col) > 0 { n[$2]++; r[$2, n[$2]] = log($4); d[$2, n[$2]] = log($(col)) }
        function interp(m, x,   i, lo, hi, t) {  # D of mode m at log-rate x (points sorted by rate below)
          for (i = 1; i < n[m]; i++) {
            lo = r[m, i]; hi = r[m, i + 1]
            if ((x - lo) * (x - hi) <= 0 && hi != lo) { t = (x - lo) / (hi - lo); return d[m, i] + t * (d[m, i + 1] - d[m, i]) }
          }
          return "none"
        }
        END {
          if (n["dct"] < 2 || n["predictive"] < 2) { printf "* %s: not enough points.\n", label; exit }
          # sort each mode by rate (insertion sort; a handful of points)
          for (mi = 0; mi < 2; mi++) {
            m = mi ? "dct" : "predictive"
            for (i = 2; i <= n[m]; i++) for (j = i; j > 1 && r[m, j] < r[m, j - 1]; j--) {
              t = r[m, j]; r[m, j] = r[m, j - 1]; r[m, j - 1] = t; t = d[m, j]; d[m, j] = d[m, j - 1]; d[m, j - 1] = t }
          }
          lo = r["dct", 1] > r["predictive", 1] ? r["dct", 1] : r["predictive", 1]
          hi = r["dct", n["dct"]] < r["predictive", n["predictive"]] ? r["dct", n["dct"]] : r["predictive", n["predictive"]]
          if (lo >= hi) { printf "* %s: the two modes cover disjoint bit-rate ranges; no comparison at equal rate.\n", label; exit }
          steps = 400; prev = ""; crossings = ""; first = ""; lastsign = ""
          for (s = 0; s <= steps; s++) {
            x = lo + (hi - lo) * s / steps
            a = interp("dct", x); b = interp("predictive", x)
            if (a == "none" || b == "none") continue
            sign = (a < b) ? "dct" : "predictive"
            if (first == "") first = sign
            if (lastsign != "" && sign != lastsign) crossings = crossings sprintf(" %.2f kbit/s;", exp(x))
            lastsign = sign
          }
          printf "* %s, over %.2f–%.2f kbit/s (the range both modes cover): ", label, exp(lo), exp(hi)
          if (crossings == "") printf "no crossing — %s is better (lower distortion at equal rate) throughout.\n", first == "dct" ? "DCT" : "predictive"
          else printf "%s is better at the low end; the curves cross at%s %s is better above the last crossing.\n", first == "dct" ? "DCT" : "predictive", crossings, lastsign == "dct" ? "DCT" : "predictive"
        }' "$tsv"
    done
    echo
  done
} > "$here/results-rd.md"
echo "rd_study: wrote $here/rd_study.tsv, $here/results-rd.md, $here/rd_plot.png" >&2
