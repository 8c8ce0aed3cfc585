"""orbit, continuation, doubling_curves, optimize and fit against `vibrobot orbit`,
`continue` (one parameter and `--follow period-doubling`), `optimize` and `fit`: the same
numbers bit for bit (orbit.json, branch.csv, curves.csv, optimum.json and history.csv, fit.json
and fitted.toml field by field), and results that pickle."""

import copy
import pickle

import numpy as np
import pytest
from conftest import SCENARIOS, numbers, read_csv, read_json, same_bits, same_column

import vibrobot

DAMPED = SCENARIOS / "solenoid_damped.toml"
FIG6 = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"


def round_trips(x):
    for c in (pickle.loads(pickle.dumps(x)), copy.deepcopy(x)):
        assert type(c) is type(x)
        yield c


def same_as_csv(table, path):
    """`table`'s columns are those of the CSV file at `path`, numbers bit for bit."""
    header, cols = read_csv(path)
    assert list(table) == header
    for h in header:
        if table[h].dtype == np.float64:
            assert same_bits(table[h], numbers(cols[h])), h
        else:
            assert list(table[h]) == cols[h], h


def test_orbit_matches_the_command_line(run_cli):
    sets = ["excitation.frequency_hz=10", "simulation.t_end_s=200"]
    out = run_cli("orbit", str(DAMPED), *[a for s in sets for a in ("--set", s)])
    o = vibrobot.orbit(vibrobot.Scenario.load(DAMPED, set=sets))
    assert dict(o) == read_json(out / "orbit.json")
    assert o.period_multiple == 3 and o.stability == "stable"
    assert list(o.trace) == ["t", "x1", "v1", "x2", "v2"] and len(o.trace["t"]) == 1001
    assert o.trace["t"][-1] == o.period_s
    assert o.floquet.dtype == np.complex128 and abs(o.floquet[0]) == o.multipliers[0]["modulus"]
    assert repr(o).startswith("<vibrobot.Orbit solenoid period-3: mean speed")
    for c in round_trips(o):
        assert dict(c) == dict(o) and same_bits(c.trace["v1"], o.trace["v1"])
    with pytest.raises(ValueError, match=r"give multiple=n"):
        vibrobot.orbit(vibrobot.Scenario.load(DAMPED, set=["excitation.frequency_hz=10.5", "simulation.t_end_s=5"]))
    with pytest.raises(ValueError, match=r"multiple = 0: must be at least 1"):
        vibrobot.orbit(vibrobot.Scenario.load(DAMPED), multiple=0)
    with pytest.raises(ValueError, match=r"multiple = -1: must be at least 0"):
        vibrobot.orbit(vibrobot.Scenario.load(DAMPED), multiple=-1)


def test_orbit_by_multiple_shooting_matches_the_command_line(run_cli):
    # The unstable period-1 orbit at 9 Hz seen as period 3, from a state 10 % off it.
    sets = [
        "excitation.frequency_hz=9", "initial.x1_m=-0.0056480", "initial.v1_m_s=0.069401",
        "initial.x2_m=0.0056480", "initial.v2_m_s=-0.042449",
    ]
    flags = ["--guess", "initial", "--multiple", "3", "--shooting", "multiple"]
    out = run_cli("orbit", str(DAMPED), *[a for s in sets for a in ("--set", s)], *flags)
    s = vibrobot.Scenario.load(DAMPED, set=sets)
    o = vibrobot.orbit(s, multiple=3, shooting="multiple", guess="initial")
    assert dict(o) == read_json(out / "orbit.json")
    assert o.shooting == "multiple" and o.stability == "unstable"
    assert o.simulated_steady_mean_speed_m_s is None
    assert abs(o.section_relative_state["v1"] - 0.0771125) < 1e-6
    with pytest.raises(vibrobot.SimulationError, match=r"period multiple 257: multiple shooting takes at most 256"):
        vibrobot.orbit(s, multiple=257, shooting="multiple", guess="initial")
    with pytest.raises(ValueError, match=r"^shooting = \"double\": expected \"single\" or \"multiple\""):
        vibrobot.orbit(s, shooting="double")
    with pytest.raises(ValueError, match=r"^guess = \"rest\": expected \"attractor\" or \"initial\""):
        vibrobot.orbit(s, guess="rest")


def test_continuation_matches_the_command_line(run_cli):
    out = run_cli(
        "continue", str(DAMPED), "--vary", "excitation.frequency_hz=5.6:6", "--max-step", "0.05",
        "--set", "simulation.t_end_s=200",
    )
    s = vibrobot.Scenario.load(DAMPED, set=["simulation.t_end_s=200"])
    c = vibrobot.continuation(s, "excitation.frequency_hz", 5.6, 6.0, max_step=0.05)
    table = c.columns
    same_as_csv(table, out / "branch.csv")
    assert "period_doubling" in ";".join(table["label"])
    assert repr(c).startswith("<vibrobot.Continuation in excitation.frequency_hz: ")
    for r in round_trips(c):
        assert same_column(r.columns["mean_speed_m_s"], table["mean_speed_m_s"])
    with pytest.raises(ValueError, match=r"max_step = 2: must be in \(0, 1\]"):
        vibrobot.continuation(s, "excitation.frequency_hz", 5.6, 6.0, max_step=2.0)
    with pytest.raises(vibrobot.ScenarioError, match="no such key"):
        vibrobot.continuation(s, "robot.mass", 1.0, 2.0)


def test_doubling_curves_match_the_command_line(run_cli):
    f, gap = ("excitation.frequency_hz", (5.6, 11.5)), ("robot.delta0", (0.0085, 0.0095))
    out = run_cli(
        "continue", str(DAMPED), "--vary", "excitation.frequency_hz=5.6:11.5", "--vary", "robot.delta0=0.0085:0.0095",
        "--follow", "period-doubling", "--max-step", "0.1", "--underlay", "0",
    )
    s = vibrobot.Scenario.load(DAMPED)
    d = vibrobot.doubling_curves(s, dict([f, gap]), max_step=0.1)
    table = d.columns
    same_as_csv(table, out / "curves.csv")
    assert [c["name"] for c in d.curves] == ["period-1 to 2 from 5.8306", "period-1 to 2 from 11.1858"]
    assert d.keys == ("excitation.frequency_hz", "robot.delta0") and d.second_start == 0.009
    assert d.branch["name"] == "period-1" and d.failures == []
    assert all(e["edge"] for c in d.curves for e in c["ends"])
    assert repr(d).startswith("<vibrobot.DoublingCurves in excitation.frequency_hz x robot.delta0: 2 curve(s)")
    for r in round_trips(d):
        assert same_column(r.columns["test_function"], table["test_function"])
    with pytest.raises(ValueError, match=r"^vary: 1 keys given; the curves need two"):
        vibrobot.doubling_curves(s, dict([f]))
    with pytest.raises(ValueError, match=r"max_step = 2: must be in \(0, 1\]"):
        vibrobot.doubling_curves(s, dict([f, gap]), max_step=2.0)
    with pytest.raises(vibrobot.ScenarioError, match="vary robot.mass: no such key"):
        vibrobot.doubling_curves(s, dict([f, ("robot.mass", (1, 2))]))


def test_optimize_matches_the_command_line(run_cli):
    out = run_cli(
        "optimize", str(DAMPED), "--vary", "excitation.frequency_hz=3:6", "--objective", "max:steady_mean_speed_m_s",
        "--constraint", "max_accel_m_s2<=40", "--evaluations", "16", "--landscape", "0", "--threads", "2",
    )
    s = vibrobot.Scenario.load(DAMPED)
    o = vibrobot.optimize(
        s, {"excitation.frequency_hz": (3, 6)}, "max:steady_mean_speed_m_s", constraints=["max_accel_m_s2<=40"],
        evaluations=16, threads=1,
    )
    assert dict(o) == read_json(out / "optimum.json")
    header, cols = read_csv(out / "history.csv")
    assert list(o.trace) == header
    for h in header:
        col = o.trace[h]
        if col.dtype == np.float64:
            assert same_bits(col, numbers(cols[h])), h
        elif col.dtype == bool:
            assert list(col) == [c == "true" for c in cols[h]], h
        else:
            assert [str(v) for v in col] == cols[h], h
    assert 3 <= o.best["excitation.frequency_hz"] <= 6 and o.stop == "budget"
    assert o.objective["value"] == np.nanmax(o.trace["objective"][o.trace["feasible"]])
    assert repr(o).startswith("<vibrobot.Optimum max:steady_mean_speed_m_s = ")
    for c in round_trips(o):
        assert dict(c) == dict(o)
    with pytest.raises(ValueError, match=r"^objective fastest: expected max:FIELD or min:FIELD"):
        vibrobot.optimize(s, {"excitation.frequency_hz": (3, 6)}, "fastest")
    with pytest.raises(vibrobot.ScenarioError, match=r"vary excitation.frequency_hz: bounds \(6, 3\): must be finite numbers, low < high"):
        vibrobot.optimize(s, {"excitation.frequency_hz": (6, 3)}, "max:steady_mean_speed_m_s")
    with pytest.raises(ValueError, match=r"^evaluations = 2: must be at least"):
        vibrobot.optimize(s, {"excitation.frequency_hz": (3, 6)}, "max:steady_mean_speed_m_s", evaluations=2)


def test_fit_to_a_trace_matches_the_command_line(run_cli):
    run = run_cli("run", str(DAMPED), "--set", "simulation.t_end_s=1", "--set", "output.sample_hz=100")
    trace = run / "timeseries.csv"
    sets = ["robot.c1=1", "output.sample_hz=100"]
    out = run_cli(
        "fit", str(DAMPED), "--data", str(trace), "--vary", "robot.c1=0.1:2", *[a for s in sets for a in ("--set", s)],
        "--starts", "1",
    )
    s = vibrobot.Scenario.load(DAMPED, set=sets)
    f = vibrobot.fit(s, {"robot.c1": (0.1, 2)}, data=trace, starts=1)
    expected = read_json(out / "fit.json")
    assert dict(f) == expected
    assert f.scenario == vibrobot.Scenario.load(out / "fitted.toml")
    assert abs(f.fitted["robot.c1"] - 0.5) < 1e-6
    # The same trace as columns in memory gives the same fit (only the data's name differs).
    header, cols = read_csv(trace)
    g = vibrobot.fit(s, {"robot.c1": (0.1, 2)}, data={h: numbers(cols[h]) for h in header}, starts=1)
    assert g["parameters"] == f["parameters"]
    assert list(f.prediction) == ["t", "x1", "v1", "a1", "x2"]
    assert same_bits(f.prediction["t"], numbers(cols["t"]))
    assert repr(f).startswith("<vibrobot.Fit robot.c1 = 0.5")
    for c in round_trips(f):
        assert dict(c) == dict(f) and c.scenario == f.scenario
    with pytest.raises(ValueError, match="one of them"):
        vibrobot.fit(s, {"robot.c1": (0.1, 2)})


def test_fit_to_points_matches_the_command_line(run_cli, tmp_path):
    points = tmp_path / "points.csv"
    points.write_text(
        "quantity,t_s,frequency_hz,value,tolerance,source\n"
        "x1,1,3,0.0369,0.001,run at 3 Hz\n"
        "x1,1,9,0.1286,0.001,run at 9 Hz\n"
        "steady_mean_speed,,6,0.0918,0.001,closed form\n"
    )
    out = run_cli("fit", str(FIG6), "--points", str(points), "--vary", "robot.r=0.01:0.05", "--set", "robot.r=0.02", "--starts", "1")
    f = vibrobot.fit(vibrobot.Scenario.load(FIG6, set="robot.r=0.02"), {"robot.r": (0.01, 0.05)}, points=points, starts=1)
    assert dict(f) == read_json(out / "fit.json")
    assert f.prediction is None
