"""Python overhead against the Rust run time, and a 1000-point sweep against `vibrobot sweep`.

    python crates/vibrobot-py/bench.py [path/to/vibrobot]   # default: target/release/vibrobot

Build both in release mode first (`cargo build --release -p vibrobot-cli`;
`pip install ./crates/vibrobot-py`). Prints:
- run(): per call of the 1-s Fig. 6 scenario (2001 samples), the median wall time of
  `Scenario.run()` in Python, the median Rust run time inside it (`RunResult.compute_s`),
  and the median of their difference, the overhead;
- sweep: `vibrobot.sweep` over 1000 frequencies against `vibrobot sweep` of the same grid
  (the process's wall time, and the compute time it prints), interleaved rounds, medians.
"""

import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import vibrobot

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "fig6_centrifugal_6hz_1s.toml"
cli = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "release" / "vibrobot"

s = vibrobot.Scenario.load(SCENARIO)
for _ in range(20):
    s.run()
walls, computes = [], []
for _ in range(500):
    started = time.perf_counter()
    r = s.run()
    walls.append(time.perf_counter() - started)
    computes.append(r.compute_s)
overheads = [w - c for w, c in zip(walls, computes)]
print(
    f"run(): wall {statistics.median(walls) * 1e6:.0f} us, Rust {statistics.median(computes) * 1e6:.0f} us, "
    f"overhead median {statistics.median(overheads) * 1e6:.1f} us "
    f"(quartiles {np.percentile(overheads, 25) * 1e6:.1f}-{np.percentile(overheads, 75) * 1e6:.1f} us)"
)

# The CLI's grid 1:12:1000 is a + (i / 999) (b - a); the same values are passed to Python.
values = [1.0 + (i / 999) * (12.0 - 1.0) for i in range(1000)]
vary = {"excitation.frequency_hz": values}
py_times, cli_walls, cli_computes = [], [], []
with tempfile.TemporaryDirectory() as tmp:
    for k in range(7):
        started = time.perf_counter()
        table = vibrobot.sweep(s, vary)
        py_times.append(time.perf_counter() - started)
        started = time.perf_counter()
        out = subprocess.run(
            [str(cli), "sweep", str(SCENARIO), "--vary", "excitation.frequency_hz=1:12:1000", "--out", f"{tmp}/s{k}"],
            check=True, capture_output=True, text=True,
        ).stdout
        cli_walls.append(time.perf_counter() - started)
        cli_computes.append(float(re.search(r"points in ([0-9.]+) s", out).group(1)))
assert table.rows == 1000 and all(e == "" for e in table["error"])
py, cw, cc = (statistics.median(x) for x in (py_times, cli_walls, cli_computes))
print(
    f"sweep of 1000 points: Python {py:.3f} s; vibrobot sweep {cw:.3f} s wall, {cc:.3f} s computing "
    f"(Python / CLI wall {py / cw:.3f}, Python / CLI computing {py / cc:.3f}); rounds {py_times} {cli_walls}"
)
