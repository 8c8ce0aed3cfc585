#!/usr/bin/env bash
# vibrobot against SciPy: sets up bench/.venv (numpy, scipy from PyPI), then runs the
# comparison, which starts the SciPy peer as a server and interleaves the two programs'
# repetitions on the paper's 3-s cases at rtol 1e-3 ... 1e-12: ROUNDS rounds (default 5),
# SciPy REPS repetitions per round (default 5), vibrobot right before or after it. Prints the
# table (median speed-up, its range over rounds, noisy rounds; last line: the smallest
# speed-up) and writes work-precision diagrams, versus_scipy.csv and rounds.csv into bench/out/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x bench/.venv/bin/python ]; then
  python3 -m venv bench/.venv
  bench/.venv/bin/pip install --quiet numpy==2.4.6 scipy==1.17.1
fi
echo "load before: $(uptime)" >&2
cargo run --release --quiet --locked -p vibrobot-cli --no-default-features --example versus_scipy -- \
  bench/out "${ROUNDS:-5}" "${REPS:-5}" bench/.venv/bin/python bench/scipy_peer.py
echo "load after: $(uptime)" >&2
