#!/usr/bin/env bash
# The optimiser's and the fitter's targets on this machine, with the release binary: (1) a 3-parameter fit
# (excitation.amplitude_n, robot.c1, robot.rolling_damping_n_s_m) of a 3-s trace of the damped
# solenoid (x1, v1 at 100 Hz, made by vibrobot at 3.979 N, 0.5 N s/m, 2 N s/m) from four starts,
# target < 5 s; (2) a 2-parameter optimisation (frequency x impact gap) of the damped solenoid's
# steady mean speed, target within 0.1 % of the optimum in < 10 s, seeds 1, 2, 3, with and
# without the gradient polish; (3) the calibrations of `vibrobot reproduce`. REPS repetitions
# each (default 3). Prints wall times, the fitted values and the optimum found; the load
# average before and after.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${REPS:-3}
cargo build --release --quiet --locked -p vibrobot-cli
bin=target/release/vibrobot
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "load before: $(uptime)"
wall() { local s e; s=$(date +%s.%N); "$@" >"$tmp/log" 2>&1; e=$(date +%s.%N); echo "$e - $s" | bc; }
sc=scenarios/solenoid_damped.toml
$bin run $sc --set simulation.t_end_s=3 --set output.sample_hz=100 --out "$tmp/trace" >/dev/null
cut -d, -f1-3 "$tmp/trace/timeseries.csv" >"$tmp/trace.csv"
for i in $(seq "$reps"); do
  t=$(wall $bin fit $sc --data "$tmp/trace.csv" --set output.sample_hz=100 \
    --set excitation.amplitude_n=3 --set robot.c1=1 --set robot.rolling_damping_n_s_m=3 \
    --vary excitation.amplitude_n=2:6 --vary robot.c1=0.1:2 --vary robot.rolling_damping_n_s_m=0.5:5 \
    --starts 4 --out "$tmp/fit$i")
  echo "fit, 3 parameters, 3-s trace: ${t} s; $(grep -c . "$tmp/trace.csv") rows; $(grep ' ± ' "$tmp/log" | cut -d' ' -f1,3 | tr '\n' ' ')"
done
# The optimum of frequency x gap, 0.471482771559 m/s at the gap's lower bound (the polish's
# converged value from seeds 1-3, equal to a golden-section search over frequency at that
# bound to 1e-9: tests/optimize.rs). The search alone (--polish 0), and the search with the
# gradient polish after 60 and 500 evaluations.
best=0.471482771559
for seed in 1 2 3; do
  for run in "500 0" "60 50" "500 50"; do
    set -- $run
    t=$(wall $bin optimize $sc --vary excitation.frequency_hz=2:12 --vary robot.delta0=0.002:0.02 \
      --objective max:steady_mean_speed_m_s --seed $seed --evaluations "$1" --polish "$2" --landscape 0 \
      --out "$tmp/opt$seed-$1-$2")
    read -r found total polished < <(python3 -c "import json; d = json.load(open('$tmp/opt$seed-$1-$2/optimum.json')); print(d['objective']['value'], d['evaluations'], d['polish']['evaluations'])")
    echo "optimize, 2 parameters, seed $seed, search budget $1, polish $polished evaluations ($total in all): ${t} s; best $found m/s ($(python3 -c "print(f'{1 - $found / $best:.1e}')") below $best relative)"
  done
done
for i in $(seq "$reps"); do
  t=$(wall $bin reproduce --out "$tmp/repro$i")
  echo "reproduce with calibrations: ${t} s; $(grep calibrated "$tmp/log" | tr -s ' ' | tr '\n' ';')"
done
echo "load after: $(uptime)"
