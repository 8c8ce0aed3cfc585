"""Runs from a given state: `RunResult.final_state` (the `initial.*` keys of the final time and
state) continues a run as overrides, the continued run ends where the longer run does and
equals the command line's run with the same overrides; a key the model's state lacks is a
`ScenarioError` naming it."""

import pytest
from conftest import SCENARIOS, read_json

import vibrobot

FIG5 = SCENARIOS / "fig5_solenoid_6hz_1s.toml"
TIGHT = {"simulation.rtol": 1e-11, "simulation.atol": 1e-13}


def test_a_run_continued_from_its_final_state_is_the_longer_run(run_cli):
    s = vibrobot.Scenario.load(FIG5).with_(TIGHT)
    first = s.run()
    end = first.final_state
    assert end["initial.t_s"] == 1.0
    assert set(end) == {"initial.t_s", "initial.x1_m", "initial.v1_m_s", "initial.x2_m", "initial.v2_m_s"}
    continued = s.with_(end).run()
    whole = s.with_({"simulation.t_end_s": 2.0}).run()
    # The samples are the longer run's from the first at or after 1 s.
    later = int((whole.t >= 1.0).argmax())
    assert continued.t.tolist() == whole.t[later:].tolist()
    # The same solution to within the tolerance (the Rust tests give the measured differences:
    # 1.1e-10 of the state's scale and less at rtol 1e-11).
    a, b = continued.summary["final_state"], whole.summary["final_state"]
    scale = max([1.0] + [abs(v) for v in b.values()])
    for name in b:
        assert abs(a[name] - b[name]) <= 1e-7 * scale, (name, a[name], b[name])
    assert continued.final_state["initial.t_s"] == 2.0
    # The command line's run with the same overrides, number for number.
    sets = [f"{k}={v!r}" for k, v in {**TIGHT, **end}.items()]
    out = run_cli("run", str(FIG5), *[a for kv in sets for a in ("--set", kv)])
    assert continued.summary == read_json(out / "summary.json")


def test_the_initial_keys_are_checked_against_the_model():
    s = vibrobot.Scenario.load(FIG5)
    with pytest.raises(vibrobot.ScenarioError) as e:
        s.with_({"initial.i_a": 0.1}).run()
    assert e.value.key == "initial.i_a"
    assert str(e.value).startswith("initial.i_a = 0.1: must be a component of this model's state")
    with pytest.raises(vibrobot.ScenarioError) as e:
        s.with_({"initial.v1_m_s": float("nan")})
    assert e.value.key == "initial.v1_m_s"
    # Sample times lie within the run's own span.
    later = s.with_({"initial.t_s": 1.0})
    assert later.run(t_eval=[1.0, 1.5]).t.tolist() == [1.0, 1.5]
    with pytest.raises(ValueError, match=r"t_eval\[0\] = 0.5 must be within \[initial.t_s, "):
        later.run(t_eval=[0.5])
