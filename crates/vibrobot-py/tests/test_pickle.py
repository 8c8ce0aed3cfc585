"""Every result pickles and deep-copies to an equal object, so that multiprocessing and
Dask can return results: a process pool's map returns runs."""

import copy
import multiprocessing
import pickle

import numpy as np
from conftest import SCENARIOS, same_column

import vibrobot

FIG6 = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"


def run_at(frequency_hz):
    """A run of Fig. 6 at one frequency (in a pool's worker process)."""
    return vibrobot.Scenario.load(FIG6).with_({"excitation.frequency_hz": frequency_hz}).run()


def same_run(a, b):
    assert a.names == b.names and a.summary == b.summary and a.notes == b.notes
    for n in a.names:
        assert same_column(a[n], b[n]), n
    assert a.events.dtype == b.events.dtype
    for n in a.events.dtype.names:
        assert same_column(a.events[n], b.events[n]), n
    return True


def copies(x):
    return [pickle.loads(pickle.dumps(x)), copy.deepcopy(x), copy.copy(x)]


def test_a_run_pickles_and_deep_copies():
    r = run_at(6.0)
    r.events  # built lazily: both states copy
    for c in copies(r) + copies(run_at(3.0)):
        assert isinstance(c, vibrobot.RunResult)
    for c in copies(r):
        assert same_run(c, r)


def test_a_table_a_steady_state_and_a_diagram_pickle_and_deep_copy():
    s = vibrobot.Scenario.load(FIG6)
    t = vibrobot.sweep(s, {"excitation.frequency_hz": [3.0, 6.0]})
    for c in copies(t):
        assert isinstance(c, vibrobot.Table) and c.points == t.points and list(c) == list(t)
        assert list(c.axes) == list(t.axes) and same_column(c.axes["excitation.frequency_hz"], t.axes["excitation.frequency_hz"])
        for k in t:
            assert same_column(c[k], t[k]), k
    st = vibrobot.steady(s)
    for c in copies(st):
        assert isinstance(c, vibrobot.Steady) and c.periodicity == st.periodicity
        assert same_column(c.strobe, st.strobe)
    b = vibrobot.bifurcation(s, "excitation.frequency_hz", [3.0, 6.0], skip=5, samples=3)
    for c in copies(b):
        assert isinstance(c, vibrobot.Bifurcation) and c.names == b.names and c.errors == b.errors
        assert same_column(c.samples, b.samples) and same_column(c.values, b.values)


def test_a_process_pool_returns_runs():
    # A fresh interpreter per worker ("spawn"): nothing is inherited but what is pickled.
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        runs = pool.map_async(run_at, [3.0, 6.0]).get(timeout=300)  # a hang ceiling, not a time limit
    for r, f in zip(runs, [3.0, 6.0]):
        assert same_run(r, run_at(f))
        assert np.all(np.isfinite(r.x1))
