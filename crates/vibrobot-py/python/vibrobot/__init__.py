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
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _vibrobot
from ._vibrobot import Scenario, __version__, keys
from .errors import OptimizeInterrupted, ScenarioError, SimulationError, SweepInterrupted
from .results import Bifurcation, Continuation, DoublingCurves, Fit, Optimum, Orbit, RunResult, Steady, Table

__all__ = [
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "SweepInterrupted",
    "OptimizeInterrupted",
    "RunResult",
    "Steady",
    "Table",
    "Bifurcation",
    "Orbit",
    "Continuation",
    "DoublingCurves",
    "Optimum",
    "Fit",
    "steady",
    "sweep",
    "bifurcation",
    "orbit",
    "continuation",
    "doubling_curves",
    "optimize",
    "fit",
    "grid_points",
    "keys",
    "STEADY_DEFAULTS",
    "__version__",
]

def __dir__() -> list:
    # The package's names, not the modules it imports (numpy, math, typing).
    return sorted([*__all__, "distributed", "errors", "results"])


STEADY_DEFAULTS: Mapping[str, Any] = dict(_vibrobot.STEADY_DEFAULTS)
"""The steady-state settings used when an argument is None (those of ``vibrobot steady``)."""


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


def _threads(threads: Optional[int]) -> Optional[int]:
    if threads is None:
        return None
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads = {threads!r}: must be a whole number >= 1 (or None: all cores)")
    if threads < 1:
        raise ValueError(f"threads = {threads!r}: must be at least 1 (or None: all cores)")
    return int(threads)


#: What ``progress=`` takes: False, True (a tqdm bar if tqdm is installed, else a line on
#: stderr now and then), or a callable ``f(done, total)``.
Progress = Union[bool, Callable[[int, int], Any]]


def _progress(progress: Progress, total: int, what: str) -> Optional[Callable[[int, int], Any]]:
    """The callback of ``progress=``, called with the points done so far."""
    if progress is False or progress is None:
        return None
    if callable(progress):
        return progress
    if progress is not True:
        raise TypeError(f"progress = {progress!r}: must be True, False or a callable f(done, total)")
    try:
        from tqdm.auto import tqdm
    except ImportError:
        import sys

        shown = [-1]

        def line(done: int, total: int) -> None:
            tenth = done * 10 // max(total, 1)
            if tenth != shown[0] or done == total:
                shown[0] = tenth
                print(f"vibrobot {what}: {done} of {total} points", file=sys.stderr, flush=True)

        return line
    bar = tqdm(total=total, desc=f"vibrobot {what}", unit="point")

    def update(done: int, total: int) -> None:
        bar.update(done - bar.n)
        if done == total:
            bar.close()

    return update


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
    progress: Progress = False,
) -> Table:
    """Steady states over a grid, as ``vibrobot sweep``: one row per point.

    ``vary`` maps scenario keys to their values (SI units, as in the scenario); the grid is
    their Cartesian product in row-major order (the last key varies fastest), like
    repeated ``--vary``. ``threads``: worker threads (None: all cores). ``points``: run only
    these grid indices (as a Dask chunk does). The steady-state settings are those of
    :func:`steady`. A point that fails gives a row with its ``error``; it never stops the
    sweep. Ctrl-C lets the points under way finish and raises :class:`SweepInterrupted`,
    whose ``.table`` holds the finished rows. ``progress``: True for a progress bar (tqdm
    where installed, else a line on stderr at every tenth), or ``f(done, total)`` called
    about every 50 ms while the sweep runs.
    """
    opts = _options(tol, periods, state_tol, max_multiple, full)
    pts = None if points is None else [int(p) for p in points]
    axes = _axes(vary)
    count = len(pts) if pts is not None else math.prod(len(a) for _, a in axes)
    report = _progress(progress, count, "sweep")
    columns, total, interrupt = _vibrobot.sweep(scenario, axes, pts, _threads(threads), report, **opts)
    table = Table(columns, total, dict(axes))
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
    """Stroboscopic samples of the relative state against ``key``, as
    ``vibrobot bifurcation``: at each value, ``skip`` excitation periods are discarded, then
    ``samples`` samples are taken one period apart. Each value starts from rest (in
    parallel), or with ``continuation`` from the previous value's final state (in order).
    """
    ((k, a),) = _axes({key: values})
    names, array, errors = _vibrobot.bifurcation(scenario, k, a, int(skip), int(samples), bool(continuation))
    return Bifurcation(k, np.array(a), list(names), array, list(errors))


def orbit(
    scenario: Scenario,
    *,
    multiple: Optional[int] = None,
    tol: float = 1e-10,
    shooting: str = "single",
    guess: str = "attractor",
) -> Orbit:
    """The periodic orbit near the attractor a simulation from rest reaches, as
    ``vibrobot orbit`` finds it: Newton on the period-``multiple`` stroboscopic map (None: the period
    the simulation finds) from where the simulation ended, to ``tol`` on
    ``|P(r) - r| / (1 + |r|)`` (multiple shooting: ``max |P(r_i) - r_(i+1)| / (1 + max |r_i|)``).
    ``simulation.t_end_s`` limits that simulation.

    ``shooting="multiple"`` solves for the orbit's ``multiple`` section states joined by the
    one-period map instead (multiple shooting, ``--shooting multiple``): for unstable orbits and
    long periods, whose ``multiple``-period map stretches a guess's error too far for single
    shooting. ``guess="initial"`` starts Newton at the scenario's ``initial.*`` state itself,
    with no simulation first (period 1 unless ``multiple`` is given; ``--guess initial``):
    the way to an unstable orbit no simulation settles on. Raises ValueError where the motion
    is not periodic and no ``multiple`` is given, and :class:`SimulationError` where no orbit
    is found.
    """
    m = None if multiple is None else _whole("multiple", multiple)
    fields, trace = _vibrobot.orbit(scenario, m, float(tol), str(shooting), str(guess))
    return Orbit(fields, trace)


def continuation(
    scenario: Scenario,
    key: str,
    start: float,
    stop: float,
    *,
    multiple: Optional[int] = None,
    max_step: float = 0.005,
    depth: int = 3,
) -> Continuation:
    """The periodic orbit followed in ``key`` from ``start`` to ``stop`` (pseudo-arclength
    continuation), as ``vibrobot continue --vary KEY=START:STOP``: the orbit starts from the
    attractor at ``start`` (period ``multiple``, None: the period found), steps are at most
    ``max_step`` of the range; folds, period doublings, torus bifurcations and changes of the
    event sequence are labelled, and a period-2n branch is followed from each period
    doubling, and from theirs, ``depth`` doublings deep (1: the primary branch's only; 3:
    on to period 8n). Ctrl-C stops it at its runs' next integrator step and raises
    KeyboardInterrupt.
    """
    m = None if multiple is None else _whole("multiple", multiple)
    d = _whole("depth", depth)
    span = (float(start), float(stop))
    names, branches = _vibrobot.continuation(scenario, str(key), span, m, float(max_step), d)
    return Continuation(str(key), list(names), list(branches))


def doubling_curves(
    scenario: Scenario,
    vary: Mapping[str, Sequence[float]],
    *,
    multiple: Optional[int] = None,
    max_step: float = 0.02,
) -> DoublingCurves:
    """The period-doubling curves in the plane of two keys, as ``vibrobot continue --vary
    A=START:STOP --vary B=START:STOP --follow period-doubling``: ``vary`` maps the two keys, in
    that order, to their ranges ``(start, stop)``. The orbit (period ``multiple``, None: the
    period a simulation from rest finds) is continued in the first key at the second's
    scenario value (its range's start where that lies outside it); from each period doubling
    of that branch the curve along which a multiplier stays at -1 is followed in both keys to
    the box's edges, in steps of at most ``max_step`` of its sides; where its orbit's event
    sequence changes it is labelled ``event_sequence``. The numbers are those of
    ``curves.csv`` bit for bit. Ctrl-C stops it at its runs' next integrator step and raises
    KeyboardInterrupt.
    """
    bounds = _bounds(vary)
    if len(bounds) != 2:
        raise ValueError(f"vary: {len(bounds)} keys given; the curves need two (the plane)")
    m = None if multiple is None else _whole("multiple", multiple)
    names, start, branch, curves, failures = _vibrobot.doubling_curves(
        scenario, bounds[0], bounds[1], m, float(max_step)
    )
    keys_ = (bounds[0][0], bounds[1][0])
    return DoublingCurves(keys_, list(names), float(start), dict(branch), list(curves), list(failures))


def optimize(
    scenario: Scenario,
    vary: Mapping[str, Sequence[float]],
    objective: str,
    *,
    constraints: Sequence[str] = (),
    seed: int = 1,
    evaluations: int = 1000,
    polish: int = 50,
    threads: Optional[int] = None,
    progress: Progress = False,
    tol: Optional[float] = None,
    periods: Optional[int] = None,
    state_tol: Optional[float] = None,
    max_multiple: Optional[int] = None,
    full: bool = False,
) -> Optimum:
    """The design that maximises or minimises a steady-state field, as
    ``vibrobot optimize``: ``vary`` maps each key to its bounds ``(low, high)``; ``objective`` is
    ``"max:FIELD"`` or ``"min:FIELD"`` (a numeric column of :func:`sweep`'s table);
    ``constraints`` are ``"FIELD<=V"`` or ``"FIELD>=V"``. CMA-ES with restarts from
    ``seed`` within ``evaluations`` steady-state runs, then ``polish`` iterations of a
    gradient polish (steady mean speed over real keys). The result depends on the seed
    only, not on ``threads``. The steady-state settings are those of :func:`steady`;
    ``progress`` as for :func:`sweep` (evaluations). Ctrl-C lets the evaluations under way
    finish and raises :class:`OptimizeInterrupted`, whose ``.result`` holds the best so far.
    """
    bounds = _bounds(vary)
    opts = _options(tol, periods, state_tol, max_multiple, full)
    report = _progress(progress, _whole("evaluations", evaluations), "optimize")
    fields, history, interrupted = _vibrobot.optimize(
        scenario, bounds, str(objective), [str(c) for c in constraints], _whole("seed", seed),
        _whole("evaluations", evaluations), _whole("polish", polish), _threads(threads), report, **opts,
    )
    result = Optimum(fields, history)
    if interrupted:
        raise OptimizeInterrupted(result)
    return result


def _bounds(vary: Mapping[str, Sequence[float]]) -> list:
    out = []
    for key, b in vary.items():
        a = np.asarray(b, dtype=np.float64)
        if a.shape != (2,):
            raise ScenarioError(f"vary {key}: bounds {b!r}: give (low, high)", str(key), b)
        out.append((str(key), float(a[0]), float(a[1])))
    return out


def fit(
    scenario: Scenario,
    vary: Mapping[str, Sequence[float]],
    *,
    data: Any = None,
    points: Any = None,
    starts: int = 4,
    seed: int = 1,
) -> Fit:
    """The values of the keys of ``vary`` (each within its bounds ``(low, high)``) that best
    explain a measured trace or reported points, as ``vibrobot fit`` (Levenberg–Marquardt
    from the scenario's own values, then ``starts - 1`` points drawn from ``seed``).

    ``data``: the trace, a CSV file (path) or columns (a dict or DataFrame of ``t`` in s
    and any of ``x1``, ``v1``, ``a1``, ``x2``, with optional weights ``w_x1``, ...); the run
    spans the trace. ``points``: reported points instead, a TOML or CSV file (path) as
    ``vibrobot fit --points`` reads. Ctrl-C stops the fit at its runs' next integrator step
    and raises KeyboardInterrupt.
    """
    import os

    trace_text = points_text = None
    if (data is None) == (points is None):
        raise ValueError("give data= (a measured trace) or points= (reported points), one of them")
    if points is not None:
        if not isinstance(points, (str, os.PathLike)):
            raise TypeError(f"points = {points!r}: must be the path of a TOML or CSV file")
        origin = os.fspath(points)
        with open(origin) as f:
            points_text = f.read()
    elif isinstance(data, (str, os.PathLike)):
        origin = os.fspath(data)
        with open(origin) as f:
            trace_text = f.read()
    else:
        origin = "data"
        trace_text = _csv_text(data)
    fields, fitted, prediction = _vibrobot.fit(
        scenario, _bounds(vary), trace_text, points_text, origin, _whole("starts", starts), _whole("seed", seed)
    )
    return Fit(fields, fitted, prediction)


def _csv_text(columns: Any) -> str:
    """Columns (a mapping or DataFrame of numbers) as CSV text, each number as its shortest
    round-trip text (so the library reads the same float64 values)."""
    names = [str(n) for n in columns.keys()]
    cols = [np.asarray(columns[n], dtype=np.float64).reshape(-1) for n in columns.keys()]
    lines = [",".join(names)]
    lines += [",".join(repr(float(c[i])) for c in cols) for i in range(len(cols[0]) if cols else 0)]
    return "\n".join(lines) + "\n"


def _whole(name: str, value: Any) -> int:
    """A whole-number argument, named in its error (negative values included)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} = {value!r}: must be a whole number")
    if value < 0:
        raise ValueError(f"{name} = {value!r}: must be at least 0")
    return int(value)
