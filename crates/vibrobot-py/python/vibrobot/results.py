"""What runs and studies return: numpy arrays in SI units."""

from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas


def _xarray() -> Any:
    try:
        import xarray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_xarray() needs xarray: pip install xarray") from e
    return xarray


def short_names(names: Sequence[str]) -> Dict[str, str]:
    """Column names usable as Python identifiers (``df.query``, attribute access): a scenario
    key loses its section (``excitation.frequency_hz`` -> ``frequency_hz``), unless another
    column has that name, then its dot becomes ``_`` (``robot_m1``)."""
    bare = [n.rsplit(".", 1)[-1] for n in names]
    return {n: (b if bare.count(b) == 1 and (b == n or b not in names) else n.replace(".", "_")) for n, b in zip(names, bare)}


def _renamed(columns: Mapping[str, Any], names: str) -> Dict[str, Any]:
    if names == "full":
        return dict(columns)
    if names == "short":
        short = short_names(list(columns))
        return {short[k]: v for k, v in columns.items()}
    raise ValueError(f"names = {names!r}: must be 'full' (the names of the CSV files) or 'short' (identifiers)")


class _Columns:
    """Columns as attributes (``result.x1``), listed by ``dir()`` for tab completion. The
    class gives ``_column_map``: the columns, or None while unpickling (so that a lookup
    before the state is restored fails as AttributeError, not by recursion)."""

    def _column_map(self) -> Optional[Mapping[str, Any]]:  # pragma: no cover - overridden
        return None

    def __getattr__(self, name: str) -> Any:
        columns = self._column_map()
        if name.startswith("__") or columns is None:
            raise AttributeError(name)
        try:
            return columns[name]
        except KeyError:
            kind = type(self).__name__
            raise AttributeError(f"a {kind} has no column {name!r} (columns: {', '.join(columns)})") from None

    def __dir__(self) -> List[str]:
        columns = self._column_map() or {}
        return sorted(set(super().__dir__()) | {c for c in columns if c.isidentifier()})


class RunResult(_Columns):
    """One run from its start over ``[t0, t0 + simulation.t_end_s]``: at rest at ``t0 = 0``
    unless the scenario's ``initial.*`` keys give the state and ``initial.t_s`` the time.

    Columns (numpy float64 arrays, one value per uniform sample at ``output.sample_hz``,
    ``t = k / sample_hz`` from the first at or after ``t0``, as in ``timeseries.csv``; or, for
    ``run(t_eval=times)``, one per time of ``t_eval``, read off the integrator's dense output,
    ``t`` equal to ``t_eval``):

    - ``t``: time, s;
    - ``x1``, ``v1``, ``a1``: body displacement (m), speed (m/s) and acceleration (m/s^2);
    - the model's other state components: ``x2``, ``v2`` (plunger, m and m/s) for the
      solenoid robot; the multibody model's own columns.

    A sample at the instant of an event is the state after its jump. ``events`` is
    the event log (``events.csv``) as a structured array with fields ``t`` (s), ``kind``,
    ``guard`` and the state after each event; ``summary`` is the dict of ``summary.json``
    (the same numbers as ``vibrobot run``; with ``t_eval``, its speed and acceleration
    extrema take in those samples instead of the uniform ones); ``notes`` lists given keys
    the model ignores; ``compute_s`` is the wall time of the simulation in Rust, s.

    ``success`` and ``message``, as in SciPy's ``OdeResult``: a run returned here reached
    ``simulation.t_end_s`` (True, and the message says so); a run that fails raises
    :class:`vibrobot.SimulationError`, and Ctrl-C raises ``KeyboardInterrupt``, without a
    partial result.
    """

    def __init__(
        self,
        columns: Dict[str, np.ndarray],
        events: Dict[str, Any],
        summary: Dict[str, Any],
        notes: List[str],
        compute_s: float,
    ) -> None:
        self.columns = columns
        self._events_columns = events
        self._events: Optional[np.ndarray] = None
        self.summary = summary
        self.notes = notes
        self.compute_s = compute_s
        self.success = True
        self.message = f"the run reached simulation.t_end_s = {summary['t_end_s']:g} s"

    @property
    def names(self) -> List[str]:
        """Column names, in the order of ``timeseries.csv``."""
        return list(self.columns)

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self.__dict__.get("columns")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["t"])

    @property
    def final_state(self) -> Dict[str, float]:
        """The final time and state as ``initial.*`` keys (``summary["final_state_keys"]``):
        overrides that continue the run, ``scenario.with_(r.final_state).run()`` covering the
        next ``simulation.t_end_s``. Lumped models only (the multibody model starts at rest)."""
        keys = self.summary.get("final_state_keys")
        if keys is None:
            raise ValueError("final_state: the multibody model's runs cannot be continued (it starts at rest)")
        return dict(keys)

    @property
    def events(self) -> np.ndarray:
        """The event log: a structured array with ``t`` (s), ``kind``, ``guard`` and the
        state after the event (``x1`` m, ``v1`` m/s, ...)."""
        if self._events is None:
            cols = self._events_columns
            text = ("kind", "guard")
            width = max([len(s) for n in text for s in cols[n]] + [1])
            dtype = [(n, "f8") if n not in text else (n, f"U{width}") for n in cols]
            out = np.empty(len(cols["t"]), dtype=dtype)
            for n in cols:
                out[n] = cols[n]
            self._events = out
        return self._events

    def to_pandas(self, names: str = "full") -> Any:
        """The samples as a pandas DataFrame (needs pandas); ``names="short"`` gives
        identifiers (see :func:`short_names`)."""
        return _pandas().DataFrame(_renamed(self.columns, names))

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<vibrobot.RunResult {s['robot']} ({s['model']}), {len(self)} samples, "
            f"{len(self.events)} events, x1 = {s['final_displacement_m']:.6g} m>"
        )


class Table(_Columns, Dict[str, np.ndarray]):
    """A sweep's result table by column, a dict (so ``pandas.DataFrame(table)`` is the
    table) (the columns of ``sweep.csv``), one row per grid
    point in grid order:

    - ``point`` (int64): the grid index; then each varied key (float64);
    - ``steady_mean_speed_m_s``, ``reference_mean_speed_m_s`` (closed form, NaN where the
      model has none), ``min_speed_m_s``, ``max_speed_m_s`` (m/s), ``min_accel_m_s2``,
      ``max_accel_m_s2`` (m/s^2): float64, NaN where the point failed;
    - ``periodicity`` (text: ``period-n``, ``not periodic``, ``undecided``),
      ``period_multiple`` (int64, 0 unless periodic), ``converged`` (bool);
    - ``transient_s``, ``t_end_s`` (s), ``locks_per_period``, ``grazes_per_period``,
      ``impacts_per_period`` (float64);
    - ``steady_mean_input_power_w`` (W), ``steady_cost_of_transport`` (-, NaN where the
      robot does not move or takes no net input power), ``steady_speed_per_power_m_per_j``
      (m/J, NaN without net input power): float64, over one steady period. No net input
      power: the net work over the period is at most 1e-9 of the gross work, round-off of
      a lossless exchange (``Steady.steady_no_net_input_power`` says so);
    - ``accepted_steps``, ``rejected_steps``, ``rhs_evals`` (int64, 0 where the point failed);
    - ``error`` (text, empty unless the point failed).

    ``points`` is the number of points of the whole grid; ``rows`` the number of rows here;
    ``axes`` the grid: each varied key and its values, in the order of ``vary``.
    """

    def __init__(self, columns: Mapping[str, Any], points: int, axes: Mapping[str, np.ndarray]) -> None:
        super().__init__((k, np.asarray(v, dtype=str) if isinstance(v, list) else v) for k, v in columns.items())
        self.points = points
        self.axes = {k: np.asarray(v, dtype=np.float64) for k, v in axes.items()}

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """The columns by name (the table itself)."""
        return self

    @property
    def rows(self) -> int:
        """The number of rows here (of grid points run; ``points`` counts the whole grid)."""
        return len(self["point"])

    def to_pandas(self, names: str = "full") -> Any:
        """The table as a pandas DataFrame (needs pandas); ``names="short"`` gives
        identifiers for ``df.query`` (see :func:`short_names`)."""
        return _pandas().DataFrame(_renamed(self, names))

    def to_xarray(self, names: str = "full") -> Any:
        """The table on its grid as an ``xarray.Dataset`` (needs xarray): one dimension per
        varied key, whose values are its coordinate, and each numeric or boolean column
        (``steady_mean_speed_m_s``, ``period_multiple``, ``converged``, ...) as a data
        variable of the grid's shape; ``point`` and the text columns (``periodicity``,
        ``error``) stay in the table. A grid point without a row (a chunk, an interrupted
        sweep) is NaN, the variables then all float64. ``names="short"`` gives identifiers
        (``ds.frequency_hz``, see :func:`short_names`)."""
        xr = _xarray()
        dims = list(self.axes)
        shape = tuple(len(v) for v in self.axes.values())
        at = np.unravel_index(self["point"], shape)
        complete = self.rows == self.points
        variables = {}
        for key, column in self.items():
            if key == "point" or key in self.axes or column.dtype.kind not in "biuf":
                continue
            grid = np.empty(shape, dtype=column.dtype) if complete else np.full(shape, np.nan)
            grid[at] = column
            variables[key] = grid
        given = [*dims, *variables]
        name = dict(zip(given, _renamed(dict.fromkeys(given), names)))
        return xr.Dataset(
            {name[k]: ([name[d] for d in dims], grid) for k, grid in variables.items()},
            coords={name[d]: self.axes[d] for d in dims},
        )

    @staticmethod
    def concat(parts: Sequence["Table"]) -> "Table":
        """The rows of ``parts`` (of one grid) in grid order."""
        if not parts:
            raise ValueError("Table.concat needs at least one part")
        columns = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        order = np.argsort(columns["point"], kind="stable")
        return Table({k: v[order] for k, v in columns.items()}, parts[0].points, parts[0].axes)

    def __repr__(self) -> str:
        return f"<vibrobot.Table {self.rows} of {self.points} points, columns {', '.join(self)}>"


class Steady(_Columns, Dict[str, Any]):
    """The steady state of a run from rest (the fields of ``vibrobot steady``'s
    ``steady.json``, as keys and attributes): ``periodicity``, ``period_multiple`` (None
    unless periodic), ``converged``, ``transient_s`` (s), ``steady_mean_speed_m_s``,
    ``reference_mean_speed_m_s`` (m/s, None where the model has no closed form),
    ``min_speed_m_s``, ``max_speed_m_s`` (m/s), ``min_accel_m_s2``, ``max_accel_m_s2``
    (m/s^2, over the steady window), ``steady_mean_input_power_w`` (W),
    ``steady_cost_of_transport`` (-, None where the robot does not move),
    ``steady_speed_per_power_m_per_j`` (m/J, None without net input power), over one
    steady period, ``steady_no_net_input_power`` (True where the net work over that
    period is at most 1e-9 of the gross work, round-off of a lossless exchange: the reason
    for those two Nones), ``events_per_period``, ``t_end_s`` (simulated, s),
    ``time_limit_s``, ``accepted_steps``, ``rejected_steps``, ``rhs_evals``, ``parameters``;
    and the stroboscopic samples ``strobe_t`` (s) and ``strobe`` (one row per sample, one
    column per name of ``relative_names``: ``v1`` m/s, and ``d`` = x2 - x1 m, ``v2`` m/s
    for the solenoid robot)."""

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self

    def __repr__(self) -> str:
        speed = self.get("steady_mean_speed_m_s")
        return f"<vibrobot.Steady {self.get('robot')}: {self.get('periodicity')}, steady mean speed {speed:.6g} m/s>"


class Bifurcation:
    """Stroboscopic samples of the relative state against one key: ``samples[i, k, c]`` is
    component ``names[c]`` (``v1`` m/s; ``d`` m, ``v2`` m/s for the solenoid robot) at
    sample ``k`` (after ``skip`` periods) for ``values[i]``; NaN where that value failed,
    whose message is ``errors[i]`` (None where it ran)."""

    def __init__(self, key: str, values: np.ndarray, names: List[str], samples: np.ndarray, errors: List[Optional[str]]) -> None:
        self.key = key
        self.values = values
        self.names = names
        self.samples = samples
        self.errors = errors

    def component(self, name: str) -> np.ndarray:
        """The samples of one component, shape ``(values, samples)``."""
        return self.samples[:, :, self.names.index(name)]

    def to_pandas(self, names: str = "full") -> Any:
        """One row per value and sample (the rows of ``bifurcation.csv``): the key, ``sample``
        and each component; a failed value has NaN samples (needs pandas)."""
        count = self.samples.shape[1]
        columns: Dict[str, Any] = {self.key: np.repeat(self.values, count), "sample": np.tile(np.arange(count), len(self.values))}
        for c, n in enumerate(self.names):
            columns[n] = self.samples[:, :, c].ravel()
        return _pandas().DataFrame(_renamed(columns, names))

    def __repr__(self) -> str:
        failed = sum(e is not None for e in self.errors)
        lo, hi = (float(self.values.min()), float(self.values.max())) if len(self.values) else (np.nan, np.nan)
        return (
            f"<vibrobot.Bifurcation {self.key} from {lo:g} to {hi:g}: {len(self.values)} values x "
            f"{self.samples.shape[1]} samples of {', '.join(self.names)}, {failed} failed>"
        )


class Orbit(_Columns, Dict[str, Any]):
    """A periodic orbit (the fields of ``vibrobot orbit``'s ``orbit.json``, as keys and
    attributes): ``period_multiple``, ``period_s`` (s), ``section_state`` and
    ``section_relative_state`` (by component, SI units), ``mean_speed_m_s`` (m/s),
    ``simulated_steady_mean_speed_m_s`` (m/s, None unless the simulation from rest found
    this period), ``multipliers`` (``re``, ``im``, ``modulus``), ``stability``,
    ``multipliers_on_unit_circle``, ``events`` (``t_s`` from the section, ``kind``),
    ``tangential_events``, ``shooting`` (``single``, ``multiple``), ``newton_iterations``,
    ``residual`` (of multiple shooting, the largest mismatch ``|P(r_i) - r_(i+1)|`` of its
    sections), ``robot``, ``parameters``.

    ``trace`` holds one period of the state by column (``t`` in s from the section, then
    the model's state: ``x1`` m, ``v1`` m/s, ...), 1001 samples; ``floquet`` the
    multipliers as a complex array, largest modulus first."""

    def __init__(self, fields: Mapping[str, Any], trace: Mapping[str, np.ndarray]) -> None:
        super().__init__(fields)
        self.trace = dict(trace)

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self

    @property
    def floquet(self) -> np.ndarray:
        """The Floquet multipliers, complex, largest modulus first."""
        return np.array([complex(m["re"], m["im"]) for m in self["multipliers"]], dtype=np.complex128)

    def to_pandas(self, names: str = "full") -> Any:
        """One period of the state as a DataFrame (needs pandas)."""
        return _pandas().DataFrame(_renamed(self.trace, names))

    def __repr__(self) -> str:
        moduli = ", ".join(f"{abs(z):.6g}" for z in self.floquet)
        return (
            f"<vibrobot.Orbit {self.get('robot')} period-{self['period_multiple']}: mean speed "
            f"{self['mean_speed_m_s']:.9g} m/s, {self['stability']}, |multipliers| [{moduli}]>"
        )


class Continuation:
    """Periodic orbits followed in one parameter (``vibrobot continue``): ``branches``, one
    dict per branch, the primary one first, then each period-``2n`` branch switched onto at
    a period doubling. A branch holds ``name`` (``period-n``, ``period-2n from P``),
    ``multiple``, ``stopped`` (why it ended early, None where it reached the end of the
    range) and ``stopped_at`` (the parameter there), ``periods_simulated``, ``switch_failures`` and, one entry per point:
    ``parameter`` (the key's unit), ``mean_speed_m_s`` (m/s), ``section`` (points x
    components of ``names``: the relative state at the section), ``multiplier_re`` and
    ``multiplier_im`` (points x multipliers, largest modulus first), ``stability``,
    ``events`` (the event kinds of one orbit, ``;``-joined) and ``labels`` (``fold``,
    ``period_doubling``, ``torus``, ``event_sequence`` between the previous point and this
    one, ``;``-joined).

    ``columns`` (and :meth:`to_pandas`) are the rows of ``branch.csv``, all branches."""

    def __init__(self, key: str, names: List[str], branches: List[Dict[str, Any]]) -> None:
        self.key = key
        self.names = names
        self.branches = branches

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """The columns of ``branch.csv``: ``branch``, the key, ``mean_speed_m_s``,
        ``section_<name>``, ``multiplier_<i>_modulus``, ``multiplier_1_re``,
        ``multiplier_1_im``, ``stability``, ``events``, ``label``."""
        bs = self.branches
        cat = lambda f: np.concatenate([np.asarray(f(b)) for b in bs]) if bs else np.array([])  # noqa: E731
        out: Dict[str, np.ndarray] = {
            "branch": cat(lambda b: np.array([b["name"]] * len(b["parameter"]), dtype=str)),
            self.key: cat(lambda b: b["parameter"]),
            "mean_speed_m_s": cat(lambda b: b["mean_speed_m_s"]),
        }
        for i, n in enumerate(self.names):
            out[f"section_{n}"] = cat(lambda b: b["section"][:, i])
        moduli = [np.hypot(b["multiplier_re"], b["multiplier_im"]) for b in bs]
        for i in range(len(self.names)):
            out[f"multiplier_{i + 1}_modulus"] = np.concatenate([m[:, i] for m in moduli]) if bs else np.array([])
        first = lambda b, part: b[part][:, 0] if b[part].shape[1] else np.full(len(b["parameter"]), np.nan)  # noqa: E731
        out["multiplier_1_re"] = cat(lambda b: first(b, "multiplier_re"))
        out["multiplier_1_im"] = cat(lambda b: first(b, "multiplier_im"))
        for name, field in (("stability", "stability"), ("events", "events"), ("label", "labels")):
            out[name] = cat(lambda b: np.array(b[field], dtype=str))
        return out

    def to_pandas(self, names: str = "full") -> Any:
        """The rows of ``branch.csv`` as a DataFrame (needs pandas)."""
        return _pandas().DataFrame(_renamed(self.columns, names))

    def __repr__(self) -> str:
        parts = ", ".join(f"{b['name']}: {len(b['parameter'])} points" for b in self.branches)
        return f"<vibrobot.Continuation in {self.key}: {len(self.branches)} branch(es) ({parts})>"


class DoublingCurves:
    """Period-doubling curves in the plane of two keys (``vibrobot continue --follow
    period-doubling``): ``keys`` (the two, in order), ``names`` (the section's components),
    ``second_start`` (the second key's value where the curves start), ``branch`` (the branch
    in the first key there, a dict as :class:`Continuation`'s), ``failures`` (the doublings
    where no curve started, and why) and ``curves``, one dict per doubling of the branch. A
    curve holds ``name`` (``period-n to 2n from P``), ``multiple``, ``ends`` (each half's end:
    ``parameters``, ``reason``, ``edge``: whether it reached the box's edge),
    ``periods_simulated`` and, one entry per point: ``parameters`` (points x 2, the keys'
    units), ``section`` (points x components: the relative state of the period-n orbit),
    ``critical_re``, ``critical_im`` (the multiplier nearest -1) and ``critical_distance``
    (its distance from -1), ``test_function``, ``multiplier_re`` and ``multiplier_im``
    (points x multipliers, largest modulus first), ``events`` and ``labels``
    (``;``-joined).

    ``columns`` (and :meth:`to_pandas`) are the rows of ``curves.csv``, all curves."""

    def __init__(
        self,
        keys: Sequence[str],
        names: List[str],
        second_start: float,
        branch: Dict[str, Any],
        curves: List[Dict[str, Any]],
        failures: List[str],
    ) -> None:
        self.keys = tuple(keys)
        self.names = names
        self.second_start = second_start
        self.branch = branch
        self.curves = curves
        self.failures = failures

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """The columns of ``curves.csv``: ``curve``, the two keys, ``section_<name>``,
        ``multiplier_re``, ``multiplier_im`` (the multiplier nearest -1),
        ``multiplier_distance``, ``test_function``, ``events``, ``label``."""
        cs = self.curves
        cat = lambda f: np.concatenate([np.asarray(f(c)) for c in cs]) if cs else np.array([])  # noqa: E731
        out: Dict[str, np.ndarray] = {"curve": cat(lambda c: np.array([c["name"]] * len(c["critical_re"]), dtype=str))}
        for i, key in enumerate(self.keys):
            out[key] = cat(lambda c: c["parameters"][:, i])
        for i, n in enumerate(self.names):
            out[f"section_{n}"] = cat(lambda c: c["section"][:, i])
        for name, field in (
            ("multiplier_re", "critical_re"),
            ("multiplier_im", "critical_im"),
            ("multiplier_distance", "critical_distance"),
            ("test_function", "test_function"),
        ):
            out[name] = cat(lambda c: c[field])
        for name, field in (("events", "events"), ("label", "labels")):
            out[name] = cat(lambda c: np.array(c[field], dtype=str))
        return out

    def to_pandas(self, names: str = "full") -> Any:
        """The rows of ``curves.csv`` as a DataFrame (needs pandas)."""
        return _pandas().DataFrame(_renamed(self.columns, names))

    def __repr__(self) -> str:
        parts = ", ".join(f"{c['name']}: {len(c['critical_re'])} points" for c in self.curves)
        return f"<vibrobot.DoublingCurves in {self.keys[0]} x {self.keys[1]}: {len(self.curves)} curve(s) ({parts})>"


def _csv_columns(text: str) -> Dict[str, np.ndarray]:
    """The columns of CSV text as written by the library: a column of numbers (empty fields
    as NaN; the shortest round-trip text, so exact) as float64, of whole numbers as int64,
    of ``true``/``false`` as bool, else text."""
    import csv
    import io

    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out: Dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        cells = [r[i] for r in body]
        if cells and all(c in ("true", "false") for c in cells):
            out[name] = np.array([c == "true" for c in cells], dtype=bool)
            continue
        try:
            if cells and all(c.lstrip("-").isdigit() for c in cells):
                out[name] = np.array([int(c) for c in cells], dtype=np.int64)
            else:
                out[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
        except ValueError:
            out[name] = np.array(cells, dtype=str)
    return out


class Optimum(_Columns, Dict[str, Any]):
    """An optimisation's result (the fields of ``vibrobot optimize``'s ``optimum.json``, as
    keys and attributes): ``objective`` (``spec``, ``field``, ``value``), ``best`` (the
    best feasible point by key, None if no point was feasible), ``constraints``,
    ``bounds``, ``evaluations``, ``feasible_evaluations``, ``restarts``, ``stop``
    (``budget`` or ``interrupted``), ``polish``, ``settings``, ``steady_state`` and
    ``history`` (the improvements).

    ``trace`` is ``history.csv`` by column, one entry per evaluation in order:
    ``evaluation`` (from 1), ``stage`` (``search``, ``polish``), ``restart``,
    ``generation``, the varied keys, ``objective``, each constraint's field, ``violation``,
    ``feasible``, ``best_so_far`` and ``error``."""

    def __init__(self, fields: Mapping[str, Any], history_csv: str) -> None:
        super().__init__(fields)
        self.trace = _csv_columns(history_csv)

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self

    def to_pandas(self, names: str = "full") -> Any:
        """The evaluations (``trace``) as a DataFrame (needs pandas)."""
        return _pandas().DataFrame(_renamed(self.trace, names))

    def __repr__(self) -> str:
        o = self["objective"]
        where = "no feasible point" if self["best"] is None else ", ".join(f"{k} = {v:.6g}" for k, v in self["best"].items())
        return (
            f"<vibrobot.Optimum {o['spec']} = {o['value']!r} at {where} "
            f"({self['evaluations']} evaluations, stop: {self['stop']})>"
        )


class Fit(_Columns, Dict[str, Any]):
    """A fit (the fields of ``vibrobot fit``'s ``fit.json``, as keys and attributes): the
    fitted ``parameters`` (``key``, ``value``, ``standard_error``, ``bounds``,
    ``jacobian``), the residual norm, degrees of freedom, starts and the rest of that file.

    ``scenario`` is the fitted scenario (``fitted.toml``); ``prediction`` the model's trace
    at the fit by column (``t`` s, then each fitted column: ``x1`` m, ``v1`` m/s, ``a1``
    m/s^2, ``x2`` m), None for a fit to reported points; ``fitted`` the fitted value of
    each key."""

    def __init__(self, fields: Mapping[str, Any], scenario: Any, prediction: Optional[Mapping[str, np.ndarray]]) -> None:
        super().__init__(fields)
        self.scenario = scenario
        self.prediction = None if prediction is None else dict(prediction)

    def _column_map(self) -> Optional[Mapping[str, Any]]:
        return self

    @property
    def fitted(self) -> Dict[str, float]:
        """The fitted value of each key."""
        return {p["key"]: p["value"] for p in self["parameters"]}

    def to_pandas(self, names: str = "full") -> Any:
        """The model's trace at the fit as a DataFrame (needs pandas; a fit to points has none)."""
        if self.prediction is None:
            raise ValueError("a fit to reported points has no trace")
        return _pandas().DataFrame(_renamed(self.prediction, names))

    def __repr__(self) -> str:
        fitted = ", ".join(f"{p['key']} = {p['value']:.6g} ± {p['standard_error']:.2g}" for p in self["parameters"])
        return f"<vibrobot.Fit {fitted}>"
