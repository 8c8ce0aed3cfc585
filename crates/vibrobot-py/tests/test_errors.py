"""Every error crosses as an exception naming what is wrong: ScenarioError (a ValueError
with .key and .value), SimulationError (with .time and .guard), ValueError for a bad study
argument."""

import pickle

import numpy as np
import pytest
from conftest import SCENARIOS

import vibrobot
from vibrobot import ScenarioError, SimulationError


@pytest.fixture
def base():
    return vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml")


def test_an_invalid_value_names_key_and_value(base):
    with pytest.raises(ScenarioError) as e:
        base.with_({"robot.m1": -1.5})
    assert isinstance(e.value, ValueError)
    assert (e.value.key, e.value.value) == ("robot.m1", -1.5)
    assert str(e.value) == "robot.m1 = -1.5: must be a finite number > 0"


def test_unknown_keys_wrong_types_and_kinds(base):
    with pytest.raises(ScenarioError, match="robot.mass = 2: is not a scenario key") as e:
        base.with_({"robot.mass": 2})
    assert e.value.key == "robot.mass"
    with pytest.raises(ScenarioError, match="must be a number, a whole number") as e:
        base.with_({"robot.m1": [1.0]})
    assert e.value.key == "robot.m1" and e.value.value == [1.0]
    with pytest.raises(ScenarioError, match="cannot be varied") as e:
        base.with_({"robot.kind": "solenoid"})
    with pytest.raises(ScenarioError, match="must be a word") as e:
        base.with_({"simulation.method": 3})
    assert e.value.key == "simulation.method"


def test_scenario_dicts_and_files_name_the_problem(tmp_path):
    with pytest.raises(ScenarioError, match="unknown variant `tank`") as e:
        vibrobot.Scenario.from_dict({"robot": {"kind": "tank"}})
    assert (e.value.key, e.value.value) == ("robot.kind", "tank")
    with pytest.raises(ScenarioError, match="unknown field `mass`") as e:
        vibrobot.Scenario.from_dict({"robot.kind": "centrifugal", "robot.mass": 1.0})
    assert (e.value.key, e.value.value) == ("robot.mass", 1.0)
    with pytest.raises(ScenarioError, match="missing field `robot`"):
        vibrobot.Scenario.from_dict({})
    with pytest.raises(ScenarioError, match="cannot read scenario file") as e:
        vibrobot.Scenario.load(tmp_path / "absent.toml")
    assert e.value.key is None
    with pytest.raises(ScenarioError, match="TOML syntax error"):
        vibrobot.Scenario.from_toml("[robot\nkind = 1")


def test_a_failed_simulation_gives_its_time(base):
    with pytest.raises(SimulationError, match="step limit of 5 steps") as e:
        base.with_({"simulation.max_steps": 5}).run()
    assert isinstance(e.value, RuntimeError)
    assert 0.0 < e.value.time < 1.0 and e.value.guard is None
    again = pickle.loads(pickle.dumps(e.value))
    assert (str(again), again.time) == (str(e.value), e.value.time)


def test_a_run_too_large_to_keep_is_refused(base):
    with pytest.raises(ScenarioError, match="output.max_bytes") as e:
        base.with_({"output.max_bytes": 1000}).run()
    assert e.value.key == "output.max_bytes"


def test_bad_study_arguments_name_themselves(base):
    f = {"excitation.frequency_hz": [3.0, 6.0]}
    with pytest.raises(ScenarioError, match="no such key") as e:
        vibrobot.sweep(base, {"robot.mass": [1.0]})
    assert e.value.key == "robot.mass"
    with pytest.raises(ScenarioError, match="every value must be a finite number") as e:
        vibrobot.sweep(base, {"robot.m1": [1.0, np.nan]})
    assert e.value.key == "robot.m1"
    with pytest.raises(ScenarioError, match="does not take a number") as e:
        vibrobot.sweep(base, {"simulation.method": [1.0]})
    assert e.value.key == "simulation.method"
    assert "--vary" not in str(e.value), "a Python error names no command-line flag"
    with pytest.raises(ValueError, match="threads = 0"):
        vibrobot.sweep(base, f, threads=0)
    with pytest.raises(ValueError, match="tol = -1: must be a finite number > 0"):
        vibrobot.sweep(base, f, tol=-1)
    with pytest.raises(ValueError, match="points: 2 is not a point of a grid of 2"):
        vibrobot.sweep(base, f, points=[2])
    with pytest.raises(ValueError, match="samples = 0"):
        vibrobot.bifurcation(base, "excitation.frequency_hz", [3.0], samples=0)


def test_a_failing_point_gives_a_row_not_an_exception(base):
    t = vibrobot.sweep(base, {"robot.m1": [1.05, -1.0]})
    assert list(t["error"]) == ["", "robot.m1 = -1: must be a finite number > 0"]
    assert np.isfinite(t["steady_mean_speed_m_s"][0]) and np.isnan(t["steady_mean_speed_m_s"][1])
    assert t["accepted_steps"][1] == 0 and not t["converged"][1]


def test_overrides_are_applied_together_then_checked(base):
    # Raising the time span and lowering the sample rate pass in either order; alone, the
    # time span is blamed with the value given.
    longer, sparser = {"simulation.t_end_s": 30000.0}, {"output.sample_hz": 1}
    a = base.with_({**longer, **sparser})
    b = base.with_({**sparser, **longer})
    assert a == b and a.t_end_s == 30000.0
    with pytest.raises(ScenarioError) as e:
        base.with_({"simulation.t_end_s": 1e9})
    assert (e.value.key, e.value.value) == ("simulation.t_end_s", 1e9)
    assert str(e.value).startswith("simulation.t_end_s = 1000000000: gives 2.000e12 samples at output.sample_hz = 2000")
    t = vibrobot.sweep(base, {"simulation.t_end_s": [30000.0], "output.sample_hz": [1.0]})
    assert list(t["error"]) == [""], "a point's values are checked together too"


def test_argument_errors_name_the_python_argument(base):
    f = {"excitation.frequency_hz": [3.0]}
    with pytest.raises(ValueError, match=r"threads = -1: must be at least 1") as e:
        vibrobot.sweep(base, f, threads=-1)
    assert not isinstance(e.value, OverflowError)
    with pytest.raises(TypeError, match=r"threads = 1.5"):
        vibrobot.sweep(base, f, threads=1.5)


def test_load_overrides_name_the_override_and_its_text(tmp_path):
    path = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"
    with pytest.raises(ScenarioError) as e:
        vibrobot.Scenario.load(path, set=["robot.m1=abc"])
    assert (e.value.key, e.value.value) == ("robot.m1", "abc")
    assert str(e.value) == 'set robot.m1=abc: invalid type: string "abc", expected f64'
    with pytest.raises(ScenarioError) as e:
        vibrobot.Scenario.load(path, set=["robot.m1=-2"])
    assert (e.value.key, e.value.value) == ("robot.m1", "-2")
    one = vibrobot.Scenario.load(path, set="robot.m1=2")
    assert one == vibrobot.Scenario.load(path, set=["robot.m1=2"]) == vibrobot.Scenario.load(path, set=("robot.m1=2",))
    assert one.to_dict()["robot.m1"] == 2.0
    with pytest.raises(TypeError, match=r"set = 5: must be a \"section.key=value\" string or a list of them"):
        vibrobot.Scenario.load(path, set=5)
    with pytest.raises(TypeError, match=r"set = \[1\]"):
        vibrobot.Scenario.load(path, set=[1])
