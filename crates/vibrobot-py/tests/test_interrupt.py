"""Ctrl-C stops a run, a steady state and a bifurcation diagram at the next integrator step
(a sweep, which lets its points under way finish, is tested in test_study.py): a Python
process running one is sent SIGINT and must end with KeyboardInterrupt instead of finishing
the call. Each call below would take minutes;
the ceiling only catches a hang (the machine may be loaded), it is no time limit."""

import signal
import subprocess
import sys

import pytest
from conftest import SCENARIOS

CEILING_S = 10.0

# A scenario whose runs take minutes: 10^6 s of Fig. 6, few samples, no step limit.
SETUP = f"""
import sys, vibrobot
s = vibrobot.Scenario.load({str(SCENARIOS / "fig6_centrifugal_6hz_1s.toml")!r}).with_(
    {{"simulation.t_end_s": 1e6, "output.sample_hz": 1e-3, "simulation.max_steps": 10**15}})
print("started", flush=True)
"""

CALLS = {
    "run": "s.run()",
    "steady": "vibrobot.steady(s, full=True)",
    "bifurcation": "vibrobot.bifurcation(s, 'excitation.frequency_hz', [5.0, 6.0], skip=10**8, samples=1)",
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
