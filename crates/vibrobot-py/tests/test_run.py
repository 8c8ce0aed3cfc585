"""`Scenario.run()` against `vibrobot run`: the same numbers bit for bit, the samples at
given times (`t_eval`), success and message as SciPy's results have them, and the scenario
API (load, from_dict, with_, to_toml, pickling)."""

import math
import pickle

import numpy as np
import pytest
from conftest import SCENARIOS, numbers, read_csv, read_json, same_bits

import vibrobot


@pytest.mark.parametrize("name", ["fig6_centrifugal_6hz_1s", "fig5_solenoid_6hz_1s"])
def test_run_matches_the_command_line_bit_for_bit(name, run_cli):
    path = SCENARIOS / f"{name}.toml"
    out = run_cli("run", str(path))
    r = vibrobot.Scenario.load(path).run()

    assert r.summary == read_json(out / "summary.json")
    header, cols = read_csv(out / "timeseries.csv")
    assert r.names == header
    for h in header:
        assert same_bits(r.columns[h], numbers(cols[h])), h

    header, cols = read_csv(out / "events.csv")
    assert list(r.events.dtype.names) == header
    assert len(r.events) == len(cols["t"]) > 0
    for h in header:
        if h in ("kind", "guard"):
            assert list(r.events[h]) == cols[h]
        else:
            assert same_bits(r.events[h], numbers(cols[h])), h


def test_columns_have_the_shapes_and_dtypes_of_the_samples():
    s = vibrobot.Scenario.load(SCENARIOS / "fig5_solenoid_6hz_1s.toml")
    r = s.run()
    rows = math.floor(s.t_end_s * 2000) + 1
    assert r.names == ["t", "x1", "v1", "a1", "x2", "v2"]
    for n in r.names:
        col = getattr(r, n)
        assert col.dtype == np.float64 and col.shape == (rows,), n
    assert r.t[0] == 0.0 and r.t[-1] == 1.0
    assert r.events.dtype["t"] == np.float64 and r.events.dtype["kind"].kind == "U"
    assert set(r.events["kind"]) >= {"contact_close"}
    assert r.compute_s > 0.0 and r.notes == []
    with pytest.raises(AttributeError, match="no column 'x3'"):
        r.x3


def test_a_centrifugal_run_has_no_plunger_columns():
    r = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml").run()
    assert r.names == ["t", "x1", "v1", "a1"]


def test_overrides_are_typed_and_equal_to_the_command_line_set():
    path = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"
    base = vibrobot.Scenario.load(path)
    a = base.with_({"excitation.frequency_hz": 9, "simulation.method": "dopri5"})
    b = base.with_(**{"excitation.frequency_hz": 9.0}).with_(**{"simulation.method": "dopri5"})
    c = vibrobot.Scenario.load(path, set=["excitation.frequency_hz=9", "simulation.method=dopri5"])
    assert a == b == c != base
    assert a.run().summary == c.run().summary
    assert base.to_dict()["excitation.frequency_hz"] == 6.0, "with_ leaves the original alone"
    assert a.with_({"simulation.guard_samples": np.int64(8)}).to_dict()["simulation.guard_samples"] == 8


def test_a_scenario_from_a_dict_equals_the_file():
    path = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"
    nested = {
        "robot": {"kind": "centrifugal", "m1": 1.05, "m2": 0.1, "r": 0.028},
        "excitation": {"frequency_hz": 6.0, "phase_rad": 0.0},
        "simulation": {"t_end_s": 1.0, "method": "dop853", "rtol": 1e-9, "atol": 1e-12},
        "output": {"sample_hz": 2000},
    }
    dotted = {"robot.kind": "centrifugal", **{k: v for k, v in vibrobot.Scenario.load(path).to_dict().items()}}
    assert vibrobot.Scenario.from_dict(nested) == vibrobot.Scenario.load(path)
    assert vibrobot.Scenario.from_dict(dotted) == vibrobot.Scenario.load(path)
    assert vibrobot.Scenario.from_dict({"robot": {"kind": "solenoid"}}).kind == "solenoid"


def test_toml_and_pickle_round_trip_exactly():
    s = vibrobot.Scenario.load(SCENARIOS / "fig5_solenoid_6hz_1s.toml").with_(
        {"excitation.frequency_hz": 0.1 + 0.2, "output.title": 'a "quoted", title'}
    )
    assert vibrobot.Scenario.from_toml(s.to_toml()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    assert s.to_dict()["excitation.frequency_hz"] == 0.1 + 0.2


def test_multibody_run_matches_the_command_line(run_cli, tmp_path):
    path = tmp_path / "mb.toml"
    path.write_text(
        (SCENARIOS / "fig6_centrifugal_6hz_1s.toml").read_text().replace("t_end_s = 1.0", "t_end_s = 0.2")
        + '\n[multibody]\ntime_step_s = 0.0005\n'
    )
    s = vibrobot.Scenario.load(path, set=['robot.model="multibody"'])
    assert s.is_multibody
    out = run_cli("run", str(path), "--set", 'robot.model="multibody"')
    r = s.run()
    assert r.summary == read_json(out / "summary.json")
    assert r.summary["model"] == "multibody"
    header, cols = read_csv(out / "timeseries.csv")
    assert r.names == header
    for h in header:
        assert same_bits(r.columns[h], numbers(cols[h])), h


def test_t_eval_samples_the_dense_output_at_the_times_given():
    s = vibrobot.Scenario.load(SCENARIOS / "fig5_solenoid_6hz_1s.toml")
    uniform = s.run()
    picked = [0, 1, 333, 1000, 1999, 2000]
    times = uniform.t[picked]
    r = s.run(t_eval=times)
    assert r.names == uniform.names and len(r) == len(times)
    assert same_bits(r.t, times)
    for n in r.names:
        assert same_bits(r[n], uniform[n][picked]), n
    # The same run: its events and summary, the extrema apart (they take in the samples).
    assert same_bits(r.events["t"], uniform.events["t"])
    extrema = {"min_speed_m_s", "max_speed_m_s", "min_accel_m_s2", "max_accel_m_s2"}
    assert {k: v for k, v in r.summary.items() if k not in extrema} == {
        k: v for k, v in uniform.summary.items() if k not in extrema}
    for k in extrema:
        assert r.summary[k] == pytest.approx(uniform.summary[k], rel=1e-9), k
    # Times between the uniform samples, as a list; the last one is the end of the run.
    between = s.run(t_eval=[0.0123, 0.5, 0.98765, 1.0])
    assert between.t.tolist() == [0.0123, 0.5, 0.98765, 1.0]
    assert between.x1[-1] == pytest.approx(uniform.summary["final_state"]["x1"], rel=1e-12)
    assert between.x1[1] == uniform.x1[1000]
    assert len(s.run(t_eval=[])) == 0
    # A strided view (every 500th sample, a field of a structured array) as it is.
    assert same_bits(s.run(t_eval=uniform.t[::500]).v2, uniform.v2[::500])
    assert same_bits(s.run(t_eval=uniform.events["t"][:3]).t, uniform.events["t"][:3])


def test_t_eval_at_an_event_gives_the_state_after_its_jump():
    # Fig. 6 at 12 Hz with r = 8 cm: the robot lifts off and lands (plastically: y and vy
    # jump to zero) every period.
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml").with_(
        {"ground.flight": True, "robot.r": 0.08, "excitation.frequency_hz": 12.0})
    events = s.run().events
    landings = events[events["kind"] == "landing"]
    assert len(landings) >= 2
    r = s.run(t_eval=landings["t"])
    for n in ("x1", "v1", "y", "vy"):
        assert same_bits(r[n], landings[n]), n
    before = s.run(t_eval=landings["t"] - 1e-6)
    assert np.all(before.vy < 0), "falling just before"


def test_t_eval_is_exempt_from_the_output_size_limit():
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml").with_({"output.max_bytes": 1000})
    assert len(s.run(t_eval=np.linspace(0, 1, 5))) == 5


@pytest.mark.parametrize(
    "t_eval, error, message",
    [
        ([0.5, 0.2], ValueError, r"^t_eval = \[0.5, 0.2\]: t_eval\[1\] = 0.2 must be greater than t_eval\[0\]$"),
        ([0.5, 0.5], ValueError, r"^t_eval = \[0.5, 0.5\]: t_eval\[1\] = 0.5 must be greater than t_eval\[0\]$"),
        ([0.1, float("nan")], ValueError, r"^t_eval = \[0.1, nan\]: t_eval\[1\] = nan must be a finite number$"),
        (np.array([0.0, 2.0]), ValueError,
         r"^t_eval = array\(\[0., 2.\]\): t_eval\[1\] = 2.0 must be within \[0, simulation.t_end_s = 1\]$"),
        ([-0.1], ValueError, r"^t_eval = \[-0.1\]: t_eval\[0\] = -0.1 must be within \[0, simulation.t_end_s = 1\]$"),
        ([[0.1, 0.2]], ValueError, r"^t_eval = \[\[0.1, 0.2\]\]: must be one-dimensional \(got shape \(1, 2\)\)$"),
        ("soon", TypeError, r"^t_eval = 'soon': must be a sequence of times \(s\)$"),
        (0.5, ValueError, r"^t_eval = 0.5: must be one-dimensional \(got shape \(\)\)$"),
    ],
)
def test_bad_t_eval_is_named_with_the_value_given(t_eval, error, message):
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml")
    with pytest.raises(error, match=message):
        s.run(t_eval=t_eval)


def test_the_multibody_model_takes_no_t_eval():
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml", set=['robot.model="multibody"'])
    with pytest.raises(ValueError, match=r"^t_eval = \[0.1\]: the multibody model has no dense output"):
        s.run(t_eval=[0.1])


def test_a_run_says_success_and_message_as_scipy_does():
    r = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml").run(t_eval=[0.5])
    assert r.success is True
    assert r.message == "the run reached simulation.t_end_s = 1 s"
    again = pickle.loads(pickle.dumps(r))
    assert (again.success, again.message) == (r.success, r.message)
