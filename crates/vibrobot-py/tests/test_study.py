"""steady, sweep and bifurcation against `vibrobot steady`, `sweep` and `bifurcation`;
the interpreter lock released while Rust computes; Ctrl-C keeping the finished rows."""

import _thread
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest
from conftest import SCENARIOS, numbers, read_csv, read_json, same_bits, same_column

import vibrobot

FIG6 = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"
FIG5 = SCENARIOS / "fig5_solenoid_6hz_1s.toml"
TEXT = ("periodicity", "error")


def compare_with_csv(table, path):
    header, cols = read_csv(path)
    assert list(table) == header
    assert table.rows == len(cols["point"])
    for h in header:
        if h in TEXT:
            assert list(table[h]) == cols[h], h
        elif h == "converged":
            assert list(table[h]) == [c == "true" for c in cols[h]]
        elif h == "period_multiple":
            assert list(table[h]) == [int(c) if c else 0 for c in cols[h]]
        elif table[h].dtype == np.int64:
            assert list(table[h]) == [int(c) if c else 0 for c in cols[h]], h
        else:
            assert same_bits(table[h], numbers(cols[h])), h


@pytest.mark.parametrize("path", [FIG6, FIG5])
def test_sweep_matches_the_command_line(path, run_cli):
    freqs, m2 = [3.0, 5.5, 9.0], [0.05, 0.1]
    out = run_cli(
        "sweep", str(path), "--vary", "excitation.frequency_hz=3,5.5,9", "--vary", "robot.m2=0.05,0.1",
        "--set", "simulation.t_end_s=4",
    )
    s = vibrobot.Scenario.load(path, set=["simulation.t_end_s=4"])
    t = vibrobot.sweep(s, vary={"excitation.frequency_hz": freqs, "robot.m2": np.array(m2)})
    assert t.points == t.rows == 6
    assert t["excitation.frequency_hz"].tolist() == [3.0, 3.0, 5.5, 5.5, 9.0, 9.0]
    compare_with_csv(t, out / "sweep.csv")


def test_rows_do_not_depend_on_threads_and_points_pick_rows():
    s = vibrobot.Scenario.load(FIG6)
    vary = {"excitation.frequency_hz": np.linspace(3, 9, 5)}
    one, two = vibrobot.sweep(s, vary, threads=1), vibrobot.sweep(s, vary, threads=2)
    part = vibrobot.sweep(s, vary, points=[4, 1])
    for k in one:
        assert same_column(one[k], two[k]), k
        assert same_column(part[k], one[k][[4, 1]]), k


def test_to_pandas():
    pytest.importorskip("pandas")
    s = vibrobot.Scenario.load(FIG6)
    df = vibrobot.sweep(s, {"excitation.frequency_hz": [3.0, 6.0]}).to_pandas()
    assert list(df.columns)[:3] == ["point", "excitation.frequency_hz", "steady_mean_speed_m_s"]
    assert len(df) == 2
    assert list(s.run().to_pandas().columns) == ["t", "x1", "v1", "a1"]


def test_steady_matches_the_command_line(run_cli):
    path = SCENARIOS / "solenoid_damped.toml"
    out = run_cli("steady", str(path))
    st = vibrobot.steady(vibrobot.Scenario.load(path))
    expected = read_json(out / "steady.json")
    integrator = expected.pop("integrator")
    settings = expected.pop("settings")
    defaults = dict(vibrobot.STEADY_DEFAULTS)
    stop_early = not defaults.pop("full")
    assert settings == {**defaults, "stop_early": stop_early}
    for k, v in expected.items():
        assert st[k] == v, k
    for k, v in integrator.items():
        assert st[k] == v, k
    assert st.periodicity == "period-2" and st.period_multiple == 2 and st.converged
    header, cols = read_csv(out / "strobe.csv")
    assert header == ["t", *st.relative_names] == ["t", "v1", "d", "v2"]
    assert st.strobe.shape == (len(cols["t"]), 3)
    assert same_bits(st.strobe_t, numbers(cols["t"]))
    for i, n in enumerate(st.relative_names):
        assert same_bits(st.strobe[:, i], numbers(cols[n])), n


def test_bifurcation_matches_the_command_line(run_cli):
    out = run_cli("bifurcation", str(FIG6), "--vary", "excitation.frequency_hz=3,6,9", "--skip", "20", "--samples", "4")
    b = vibrobot.bifurcation(vibrobot.Scenario.load(FIG6), "excitation.frequency_hz", [3.0, 6.0, 9.0], skip=20, samples=4)
    assert b.names == ["v1"] and b.samples.shape == (3, 4, 1) and b.errors == [None] * 3
    header, cols = read_csv(out / "bifurcation.csv")
    assert header == ["excitation.frequency_hz", "sample", "v1", "error"]
    assert same_bits(b.component("v1").ravel(), numbers(cols["v1"]))


def long_scenario():
    return vibrobot.Scenario.load(FIG6).with_({"simulation.t_end_s": 200.0, "output.sample_hz": 10.0})


def test_the_interpreter_lock_is_released_while_rust_runs():
    s = long_scenario()
    done = threading.Event()
    worker = threading.Thread(target=lambda: (s.run(), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 10, "Python ran alongside the simulation"


def timed(f):
    started = time.perf_counter()
    f()
    return time.perf_counter() - started


def test_two_threads_run_two_simulations_faster_than_one_after_the_other(cli, tmp_path):
    # This machine's second core is not always free (a shared host), so each round also
    # times two `vibrobot run` processes: a round counts where they ran side by side.
    s = long_scenario()
    s = s.with_({"simulation.t_end_s": s.t_end_s * max(1.0, 0.3 / timed(s.run))})  # a run of >= 0.3 s
    path = tmp_path / "long.toml"
    path.write_text(s.to_toml())
    cmd = [str(cli), "run", str(path), "--out"]

    def processes(together):
        outs = [tmp_path / f"p{i}" for i in range(2)]
        if together:
            assert all(p.wait() == 0 for p in [subprocess.Popen([*cmd, str(o)], stdout=subprocess.DEVNULL) for o in outs])
        else:
            for o in outs:
                subprocess.run([*cmd, str(o)], check=True, stdout=subprocess.DEVNULL)
        for o in outs:
            shutil.rmtree(o)

    def threads():
        ts = [threading.Thread(target=s.run) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    def threads_timed():
        cpu, wall = time.process_time(), time.perf_counter()
        threads()
        return time.perf_counter() - wall, time.process_time() - cpu

    # A round passes where the two threads ran side by side (process CPU time at least 1.3x
    # the wall time, impossible while one holds the lock) and finished sooner than two runs
    # one after the other. The test fails where, in two rounds, two processes ran clearly
    # side by side (< 0.7x the time) while the threads did not gain (>= 0.95x): a held lock.
    s.run()  # warm up
    rounds = []
    for _ in range(5):
        serial = timed(lambda: (s.run(), s.run()))
        parallel, cpu = threads_timed()
        if cpu > 1.3 * parallel and parallel < serial:
            return
        processes_gain = timed(lambda: processes(True)) / timed(lambda: processes(False))
        rounds.append((processes_gain, parallel / serial))
    held = [r for r in rounds if r[0] < 0.7 and r[1] >= 0.95]
    if len(held) < 2:
        pytest.skip(f"no second core free enough to tell: (processes, threads) side by side / one after the other {rounds}")
    raise AssertionError(f"threads gained nothing where processes did: {rounds}")


def test_ctrl_c_stops_a_sweep_and_keeps_the_finished_rows():
    # The interrupt comes after a wait that doubles until a row had finished, so that a busy
    # machine (a slow first row) cannot fail the test; the sweep is long enough (20 000 runs of
    # 10 s) that no wait lets it finish.
    s = vibrobot.Scenario.load(FIG6).with_({"simulation.t_end_s": 10.0})
    vary = {"excitation.frequency_hz": np.linspace(2, 12, 20000)}
    for wait_s in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0]:
        timer = threading.Timer(wait_s, _thread.interrupt_main)
        started = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt) as e:
            vibrobot.sweep(s, vary, threads=1)
        late = time.perf_counter() - started - wait_s
        timer.join()
        assert isinstance(e.value, vibrobot.SweepInterrupted)
        t = e.value.table
        assert t.rows < t.points == 20000, t.rows
        assert late < 30.0, f"the sweep went on {late:.1f} s after the interrupt"
        if t.rows > 0:
            break
    assert t.rows > 0, "no row finished before any of the interrupts"
    assert all(err == "" for err in t["error"])
    again = vibrobot.sweep(s, vary, points=list(t["point"]))
    for k in t:
        assert same_column(t[k], again[k]), k


def test_no_net_input_power_gives_no_ratios(run_cli):
    # The ideal centrifugal robot is lossless in its steady motion: its net input work over a
    # period is round-off, so its cost of transport and speed per power are none, with the
    # reason, in steady.json, sweep.csv and Python alike.
    out = run_cli("steady", str(FIG6))
    expected = read_json(out / "steady.json")
    assert expected["steady_no_net_input_power"] is True
    assert expected["steady_cost_of_transport"] is None and expected["steady_speed_per_power_m_per_j"] is None
    st = vibrobot.steady(vibrobot.Scenario.load(FIG6))
    assert st.steady_no_net_input_power is True
    assert st.steady_cost_of_transport is None and st.steady_speed_per_power_m_per_j is None
    t = vibrobot.sweep(vibrobot.Scenario.load(FIG6), {"excitation.frequency_hz": [6.0]})
    assert np.isnan(t["steady_cost_of_transport"][0]) and np.isnan(t["steady_speed_per_power_m_per_j"][0])
    # A robot with losses keeps its ratios.
    damped = vibrobot.steady(vibrobot.Scenario.load(SCENARIOS / "solenoid_damped.toml"))
    assert damped.steady_no_net_input_power is False and damped.steady_speed_per_power_m_per_j is not None
