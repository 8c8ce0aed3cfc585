#!/usr/bin/env bash
# The user guide's figures, made from the shipped scenarios by the vibrobot binary.
#
#   docs/figures.sh                      # uses target/release/vibrobot
#   VIBROBOT=/path/to/vibrobot docs/figures.sh
#
# Runs each command of the guide's worked examples in a temporary directory and copies the
# PNG each chapter shows into docs/src/figures/. Takes about a minute on a 2-core machine.
# The work-precision diagram is copied from bench/out/, the output of bench/compare.sh
# (which needs its own Python environment and is not rerun here).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
bin=${VIBROBOT:-target/release/vibrobot}
[[ $bin == /* ]] || bin="$repo/$bin"
[[ -x $bin ]] || { echo "figures.sh: no binary at $bin (build it: cargo build --release, or set VIBROBOT)" >&2; exit 1; }
dest="$repo/docs/src/figures"
mkdir -p "$dest"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
ln -s "$repo/scenarios" scenarios
v() { echo "+ vibrobot $*" >&2; "$bin" "$@" >/dev/null; }
take() { cp "$1" "$dest/$2"; echo "  -> docs/src/figures/$2" >&2; }

# Getting started, the models
v run scenarios/fig6_centrifugal_6hz_1s.toml --out out/fig6
take out/fig6/figure.png run_fig6.png
v run scenarios/fig7_solenoid_6hz_3s.toml --out out/fig7
take out/fig7/figure.png run_fig7.png
v run scenarios/capsule_forward.toml --out out/capsule
take out/capsule/figure.png run_capsule.png
v run scenarios/solenoid_coil_12v.toml --out out/coil
take out/coil/figure.png run_coil.png
v run scenarios/motor_coulomb.toml --out out/motor
take out/motor/figure.png run_motor_coulomb.png
take out/motor/energy.png energy_motor_coulomb.png
v run scenarios/solenoid_damped.toml --out out/damped
take out/damped/figure.png run_solenoid_damped.png

# Studies
v reproduce --out out/reproduce
take out/reproduce/speed_vs_frequency.png reproduce_speed_vs_frequency.png
v sweep scenarios/fig6_centrifugal_6hz_1s.toml --vary excitation.frequency_hz=1:20:200 \
  --set simulation.t_end_s=10 --out out/sweep
take out/sweep/sweep.png sweep_frequency.png
v sweep scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:60 \
  --vary robot.delta0=0.002:0.02:40 --out out/map
take out/map/sweep.png sweep_map.png
v bifurcation scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:300 --out out/bif
take out/bif/bifurcation.png bifurcation.png
v orbit scenarios/solenoid_damped.toml --set excitation.frequency_hz=10 \
  --set simulation.t_end_s=200 --out out/orbit
take out/orbit/orbit.png orbit.png
take out/orbit/orbit-phase.png orbit_phase.png
v continue scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 \
  --set simulation.t_end_s=200 --out out/continue
take out/continue/branch.png continuation.png
v continue scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 \
  --vary robot.delta0=0.002:0.02 --follow period-doubling --underlay 60 \
  --set simulation.t_end_s=200 --out out/curves
take out/curves/curves.png continuation_curves.png
v optimize scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 \
  --vary robot.delta0=0.002:0.02 --objective max:steady_mean_speed_m_s \
  --constraint 'max_accel_m_s2<=40' --seed 1 --evaluations 1000 --out out/optimize
take out/optimize/landscape.png optimize_landscape.png
take out/optimize/convergence-gap.png optimize_convergence_gap.png
# fit: a trace made by the model itself with other values, then fitted from the file's values
v run scenarios/solenoid_damped.toml --set robot.c1=0.8 --set robot.rolling_damping_n_s_m=2.5 \
  --set simulation.t_end_s=3 --set output.sample_hz=100 --out out/trace
cut -d, -f1-3 out/trace/timeseries.csv > out/trace.csv
v fit scenarios/solenoid_damped.toml --data out/trace.csv --set simulation.t_end_s=3 \
  --vary robot.c1=0.1:2 --vary robot.rolling_damping_n_s_m=0.5:5 --out out/fit
take out/fit/fit.png fit_trace.png
v fit scenarios/fig6_centrifugal_6hz_1s.toml --points scenarios/points/paper_centrifugal.toml \
  --vary robot.r=0.001:0.05 --out out/fitpoints
take out/fitpoints/fit.png fit_points.png

# Multibody
v compare scenarios/fig8_centrifugal_6hz_3s.toml --set excitation.frequency_hz=12 --out out/compare
take out/compare/fig8_centrifugal_6hz_3s.png compare_12hz.png
take out/compare/lift_off.png compare_lift_off.png

# Performance: bench/compare.sh's work-precision diagram, as recorded in bench/out/
take "$repo/bench/out/work_precision_solenoid_6_hz.png" work_precision_solenoid_6hz.png
echo "figures.sh: done" >&2
