"""Ctrl-C stops a run (lumped or multibody), a steady state, a bifurcation diagram, an orbit search, a continuation
and a fit at the next integrator step (a sweep, which lets its points under way finish, is
tested in test_study.py; an optimisation, which keeps its best point, below): a Python
process running one is sent SIGINT and must end with KeyboardInterrupt instead of finishing
the call. Each call below would take minutes; the ceiling only catches a hang (the machine
may be loaded), it is no time limit."""

import _thread
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import vibrobot
from conftest import SCENARIOS

CEILING_S = 10.0

# A scenario whose runs take minutes: 10^6 s of Fig. 6, few samples, no step limit.
SETUP = f"""
import sys, numpy as np, vibrobot
s = vibrobot.Scenario.load({str(SCENARIOS / "fig6_centrifugal_6hz_1s.toml")!r}).with_(
    {{"simulation.t_end_s": 1e6, "output.sample_hz": 1e-3, "simulation.max_steps": 10**15}})
print("started", flush=True)
"""

CALLS = {
    "run": "s.run()",
    # 10^10 steps of the multibody engine at its 1e-4 s.
    "multibody run": "s.with_({'robot.model': 'multibody'}).run()",
    "steady": "vibrobot.steady(s, full=True)",
    "bifurcation": "vibrobot.bifurcation(s, 'excitation.frequency_hz', [5.0, 6.0], skip=10**8, samples=1)",
    # Newton on the map of 10^7 periods: each evaluation runs 1.7e6 s.
    "orbit": "vibrobot.orbit(s, multiple=10**7)",
    # The first orbit, at the range's start, on the map of 10^7 periods.
    "continuation": "vibrobot.continuation(s, 'excitation.frequency_hz', 5.0, 6.0, multiple=10**7)",
    # As the continuation, in the plane of frequency and radius.
    "doubling_curves": "vibrobot.doubling_curves(s, {'excitation.frequency_hz': (5.0, 6.0), 'robot.r': (0.01, 0.05)}, multiple=10**7)",
    # A trace that spans 10^6 s: each of the fit's runs (and sensitivities) spans it too.
    "fit": "vibrobot.fit(s, {'robot.m1': (0.5, 2.0)}, data={'t': np.array([0.0, 5e5, 1e6]), 'x1': np.zeros(3)}, starts=1)",
}


@pytest.mark.parametrize("call", sorted(CALLS))
def test_ctrl_c_interrupts_a_long_call(call):
    p = subprocess.Popen(
        [sys.executable, "-c", SETUP + CALLS[call] + "\nprint('finished', flush=True)\n"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline() == "started\n", p.stderr.read()
        # The call is under way once the line is out; give it a moment to enter Rust.
        try:
            p.wait(timeout=0.5)
        except subprocess.TimeoutExpired:
            pass
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=CEILING_S)
    finally:
        p.kill()
    assert "finished" not in out
    assert p.returncode != 0
    assert "KeyboardInterrupt" in err, err


def test_ctrl_c_stops_an_optimisation_and_keeps_its_best():
    # As for a sweep (test_study.py): the interrupt comes after a wait that doubles until an
    # evaluation had finished, and the budget (10^6 steady-state evaluations) is more than any
    # wait lets it spend.
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_3hz_1s.toml")
    for wait_s in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0]:
        timer = threading.Timer(wait_s, _thread.interrupt_main)
        started = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt) as e:
            vibrobot.optimize(
                s, {"excitation.frequency_hz": (3, 12)}, "max:steady_mean_speed_m_s", evaluations=10**6, threads=1
            )
        late = time.perf_counter() - started - wait_s
        timer.join()
        assert isinstance(e.value, vibrobot.OptimizeInterrupted)
        o = e.value.result
        assert o["stop"] == "interrupted" and o["evaluations"] < 10**6
        assert late < CEILING_S, f"the optimisation went on {late:.1f} s after the interrupt"
        if o["evaluations"] > 0:
            break
    assert o["evaluations"] > 0, "no evaluation finished before any of the interrupts"
    assert len(o.trace["evaluation"]) == o["evaluations"]
    # The best point is the best of the evaluations that finished.
    assert o["objective"]["value"] == np.max(o.trace["objective"][o.trace["feasible"]])
    assert 3 <= o["best"]["excitation.frequency_hz"] <= 12
