"""vibrobot: vibration-driven robots from Python.

The same Rust crates as the ``vibrobot`` command line, with numpy arrays in and out, SI
units throughout::

    import vibrobot
    s = vibrobot.Scenario.load("scenarios/fig6_centrifugal.toml")
    r = s.with_({"excitation.frequency_hz": 9}).run()
    r.t, r.x1, r.v1, r.a1, r.summary["mean_speed_m_s"]
    table = vibrobot.sweep(s, vary={"excitation.frequency_hz": numpy.linspace(2, 12, 51)})

The interpreter lock is released while Rust computes; Ctrl-C stops a sweep and keeps the
finished rows (:class:`SweepInterrupted`). :mod:`vibrobot.distributed` runs a sweep on a
Dask cluster.
"""

import math
from typing import Any, Iterable, Mapping, Optional, Sequence

import numpy as np

from . import _vibrobot
from ._vibrobot import Scenario, __version__, keys
from .errors import ScenarioError, SimulationError, SweepInterrupted
from .results import Bifurcation, RunResult, Steady, Table

__all__ = [
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "SweepInterrupted",
    "RunResult",
    "Steady",
    "Table",
    "Bifurcation",
    "steady",
    "sweep",
    "bifurcation",
    "grid_points",
    "keys",
    "STEADY_DEFAULTS",
    "__version__",
]

#: The steady-state settings used when an argument is None (those of ``vibrobot steady``).
STEADY_DEFAULTS: Mapping[str, Any] = dict(_vibrobot.STEADY_DEFAULTS)


def _options(tol: Optional[float], periods: Optional[int], state_tol: Optional[float],
             max_multiple: Optional[int], full: bool) -> dict:
    d = STEADY_DEFAULTS
    return {
        "tol": d["tol"] if tol is None else float(tol),
        "periods": d["periods"] if periods is None else int(periods),
        "state_tol": d["state_tol"] if state_tol is None else float(state_tol),
        "max_multiple": d["max_multiple"] if max_multiple is None else int(max_multiple),
        "full": bool(full),
    }


def steady(
    scenario: Scenario,
    *,
    tol: Optional[float] = None,
    periods: Optional[int] = None,
    state_tol: Optional[float] = None,
    max_multiple: Optional[int] = None,
    full: bool = False,
) -> Steady:
    """The steady state of ``scenario`` from rest, as ``vibrobot steady`` finds it.

    ``tol``: relative tolerance on the per-period mean speed (-); ``periods``: consecutive
    periods K the tests must hold for; ``state_tol``: relative tolerance on the
    stroboscopic state (-); ``max_multiple``: largest period multiple looked for;
    ``full``: run to ``simulation.t_end_s`` (s, the time limit) even once classified.
    None takes :data:`STEADY_DEFAULTS`.
    """
    return Steady(_vibrobot.steady(scenario, **_options(tol, periods, state_tol, max_multiple, full)))


def _axes(vary: Mapping[str, Iterable[float]]) -> list:
    if not vary:
        raise ValueError("vary = {}: give at least one key and its values")
    axes = []
    for key, values in vary.items():
        a = np.ascontiguousarray(values, dtype=np.float64)
        if a.ndim != 1:
            raise ScenarioError(f"vary {key}: values must be one-dimensional (got shape {a.shape})", key, values)
        axes.append((str(key), a.tolist()))
    return axes


def grid_points(vary: Mapping[str, Iterable[float]]) -> int:
    """The number of points of the grid of ``vary`` (the product of the axis lengths)."""
    return math.prod(len(np.atleast_1d(np.asarray(v))) for v in vary.values())


def sweep(
    scenario: Scenario,
    vary: Mapping[str, Iterable[float]],
    threads: Optional[int] = None,
    *,
    points: Optional[Sequence[int]] = None,
    tol: Optional[float] = None,
    periods: Optional[int] = None,
    state_tol: Optional[float] = None,
    max_multiple: Optional[int] = None,
    full: bool = False,
) -> Table:
    """Steady states over a grid, as ``vibrobot sweep``: one row per point.

    ``vary`` maps scenario keys to their values (SI units, as in the scenario); the grid is
    their Cartesian product in row-major order (the last key varies fastest), like
    repeated ``--vary``. ``threads``: worker threads (None: all cores). ``points``: run only
    these grid indices (as a Dask chunk does). The steady-state settings are those of
    :func:`steady`. A point that fails gives a row with its ``error``; it never stops the
    sweep. Ctrl-C lets the points under way finish and raises :class:`SweepInterrupted`,
    whose ``.table`` holds the finished rows.
    """
    opts = _options(tol, periods, state_tol, max_multiple, full)
    pts = None if points is None else [int(p) for p in points]
    columns, total, interrupt = _vibrobot.sweep(scenario, _axes(vary), pts, threads, **opts)
    table = Table(columns, total)
    if interrupt is not None:
        if isinstance(interrupt, KeyboardInterrupt):
            raise SweepInterrupted(table) from interrupt
        raise interrupt
    return table


def bifurcation(
    scenario: Scenario,
    key: str,
    values: Iterable[float],
    *,
    skip: int = 200,
    samples: int = 40,
    continuation: bool = False,
) -> Bifurcation:
    """Stroboscopic samples of the relative state against ``key``, as ``vibrobot
    bifurcation``: at each value, ``skip`` excitation periods are discarded, then
    ``samples`` samples are taken one period apart. Each value starts from rest (in
    parallel), or with ``continuation`` from the previous value's final state (in order).
    """
    ((k, a),) = _axes({key: values})
    names, array, errors = _vibrobot.bifurcation(scenario, k, a, int(skip), int(samples), bool(continuation))
    return Bifurcation(k, np.array(a), list(names), array, list(errors))
