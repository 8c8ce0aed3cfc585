#!/usr/bin/env bash
# vibrobot against SciPy: sets up bench/.venv (numpy, scipy from PyPI), runs the SciPy peer
# on the paper's 3-s cases at rtol 1e-3 ... 1e-12, then vibrobot on the same cases; prints
# the comparison table (last line: the smallest speed-up) and writes work-precision
# diagrams and versus_scipy.csv into bench/out/.
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet numpy==2.4.6 scipy==1.17.1
fi
mkdir -p out
.venv/bin/python scipy_peer.py --json out/scipy.json --reps "${REPS:-5}"
cd ..
cargo run --release --quiet -p vibrobot-cli --example versus_scipy -- bench/out/scipy.json bench/out
