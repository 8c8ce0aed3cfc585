#!/usr/bin/env bash
# Peak memory of `vibrobot run` against the run length: both robots, 50 s and 5000 s at
# output.sample_hz = 400 (20 001 and 2 000 001 samples). Prints one line per run: maximum
# resident set size (GNU time's "Maximum resident set size"), wall time (m:ss) and the sizes of
# timeseries.csv and figure.svg. Usage: bench/memory.sh [path/to/vibrobot]
# (default: a release build of this checkout).
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-}"
if [ -z "$bin" ]; then
  cargo build --release --quiet -p vibrobot-cli
  bin=target/release/vibrobot
fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
printf '%-24s %7s %9s %7s %9s %14s %14s\n' scenario t_end_s samples "RSS MB" "wall" "timeseries MB" "figure.svg MB"
for sc in fig8_centrifugal_6hz_3s fig7_solenoid_6hz_3s; do
  for t_end in 50 5000; do
    dir="$out/$sc-$t_end"
    /usr/bin/time -v -o "$out/time" "$bin" run "scenarios/$sc.toml" --set simulation.t_end_s="$t_end" \
      --set output.sample_hz=400 --out "$dir" > /dev/null
    rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out/time")
    mb() { awk -v b="$(stat -c %s "$1")" 'BEGIN {printf "%.1f", b / 1e6}'; }
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$out/time")
    printf '%-24s %7s %9s %7.1f %9s %14s %14s\n' "$sc" "$t_end" $((t_end * 400 + 1)) \
      "$(awk -v k="$rss_kb" 'BEGIN {print k / 1024}')" "$wall" "$(mb "$dir/timeseries.csv")" "$(mb "$dir/figure.svg")"
  done
done
