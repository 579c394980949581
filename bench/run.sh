#!/usr/bin/env bash
# make bench: every Google Benchmark program, then the rate-distortion studies (BBA both
# modes over every BVH in ../shared/data/bvh; FBA over the VREng BAP files). Figures go
# into bench/RESULTS.md by hand, with the machine and the date (see its header).
set -euo pipefail
BIN=${1:-build/bin}
here=$(cd "$(dirname "$0")" && pwd)
out=${BENCH_OUT:-$here/../build/bench-output}
mkdir -p "$out"
for b in "$BIN"/*_bench; do
  name=$(basename "$b")
  echo "== $name" >&2
  "$b" --benchmark_min_time=0.5 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true | tee "$out/$name.txt"
done
echo "== rate-distortion: BBA predictive vs DCT" >&2
bash "$here/rd_study.sh" "$BIN"
echo "== rate-distortion: FBA" >&2
sh "$here/fba_rd.sh" "$(dirname "$BIN")" "$out/fba_rd.md"
echo "bench: outputs in $out, bench/results-rd.md, bench/rd_plot.png" >&2
