"""Fig. 6 of the paper from Python: the centrifugal robot at 3, 6 and 9 Hz over 1 s, body
acceleration, speed and displacement against time. Needs the vibrobot package and
matplotlib (`pip install "./crates/vibrobot-py[examples]"`).

    python examples/python/fig6.py [OUT.png]      # default: out/python/fig6.png
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import vibrobot  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
base = vibrobot.Scenario.load(ROOT / "scenarios" / "fig6_centrifugal_6hz_1s.toml")

fig, (ax_a, ax_v, ax_x) = plt.subplots(3, 1, sharex=True, figsize=(8, 9), constrained_layout=True)
for f in (3.0, 6.0, 9.0):
    r = base.with_({"excitation.frequency_hz": f}).run()
    label = f"{f:g} Hz: {r.summary['final_displacement_m']:.4f} m in 1 s"
    ax_a.plot(r.t, r.a1, lw=1)
    ax_v.plot(r.t, r.v1, lw=1)
    ax_x.plot(r.t, r.x1, lw=1.5, label=label)
ax_a.set_ylabel("acceleration a₁, m/s²")
ax_v.set_ylabel("speed v₁, m/s")
ax_x.set_ylabel("displacement x₁, m")
ax_x.set_xlabel("time t, s")
for ax in (ax_a, ax_v, ax_x):
    ax.grid(alpha=0.3)
ax_x.legend(loc="upper left", fontsize=9)
fig.suptitle("Centrifugal robot (paper Fig. 6): m₁ = 1.05 kg, m₂ = 0.1 kg, r = 0.028 m")

out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "python" / "fig6.png"
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=120)
print(f"wrote {out}")
