"""What runs and studies return: numpy arrays in SI units."""

from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence

import numpy as np


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas


class RunResult:
    """One run from rest over ``[0, simulation.t_end_s]``.

    Columns (numpy float64 arrays, one value per uniform sample at ``output.sample_hz``,
    ``t = k / sample_hz``), as in ``timeseries.csv``:

    - ``t``: time, s;
    - ``x1``, ``v1``, ``a1``: body displacement (m), speed (m/s) and acceleration (m/s^2);
    - the model's other state components: ``x2``, ``v2`` (plunger, m and m/s) for the
      solenoid robot; the multibody model's own columns.

    ``events`` is the event log (``events.csv``) as a structured array with fields ``t``
    (s), ``kind``, ``guard`` and the state after each event; ``summary`` is the dict of
    ``summary.json`` (the same numbers as ``vibrobot run``); ``notes`` lists given keys the
    model ignores; ``compute_s`` is the wall time of the simulation in Rust, s.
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

    @property
    def names(self) -> List[str]:
        """Column names, in the order of ``timeseries.csv``."""
        return list(self.columns)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["columns"][name]
        except KeyError:
            raise AttributeError(f"a run has no column {name!r} (columns: {', '.join(self.columns)})") from None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["t"])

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

    def to_pandas(self) -> Any:
        """The samples as a pandas DataFrame (needs pandas)."""
        return _pandas().DataFrame(self.columns)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<vibrobot.RunResult {s['robot']} ({s['model']}), {len(self)} samples, "
            f"{len(self.events)} events, x1 = {s['final_displacement_m']:.6g} m>"
        )


class Table(Mapping[str, np.ndarray]):
    """A sweep's result table by column (the columns of ``sweep.csv``), one row per grid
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
      robot does not move), ``steady_speed_per_power_m_per_j`` (m/J, NaN without input
      power): float64, over one steady period;
    - ``accepted_steps``, ``rejected_steps``, ``rhs_evals`` (int64, 0 where the point failed);
    - ``error`` (text, empty unless the point failed).

    ``points`` is the number of points of the whole grid; ``rows`` the number of rows here.
    """

    def __init__(self, columns: Dict[str, Any], points: int) -> None:
        self.columns: Dict[str, np.ndarray] = {
            k: (np.asarray(v, dtype=str) if isinstance(v, list) else v) for k, v in columns.items()
        }
        self.points = points

    @property
    def rows(self) -> int:
        return len(self.columns["point"])

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self.columns)

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        return _pandas().DataFrame(self.columns)

    @staticmethod
    def concat(parts: Sequence["Table"]) -> "Table":
        """The rows of ``parts`` (of one grid) in grid order."""
        if not parts:
            raise ValueError("Table.concat needs at least one part")
        columns = {k: np.concatenate([p.columns[k] for p in parts]) for k in parts[0].columns}
        order = np.argsort(columns["point"], kind="stable")
        return Table({k: v[order] for k, v in columns.items()}, parts[0].points)

    def __repr__(self) -> str:
        return f"<vibrobot.Table {self.rows} of {self.points} points, columns {', '.join(self.columns)}>"


class Steady(dict):  # type: ignore[type-arg]
    """The steady state of a run from rest (the fields of ``vibrobot steady``'s
    ``steady.json``, as keys and attributes): ``periodicity``, ``period_multiple`` (None
    unless periodic), ``converged``, ``transient_s`` (s), ``steady_mean_speed_m_s``,
    ``reference_mean_speed_m_s`` (m/s, None where the model has no closed form),
    ``min_speed_m_s``, ``max_speed_m_s`` (m/s), ``min_accel_m_s2``, ``max_accel_m_s2``
    (m/s^2, over the steady window), ``steady_mean_input_power_w`` (W),
    ``steady_cost_of_transport`` (-, None where the robot does not move),
    ``steady_speed_per_power_m_per_j`` (m/J, None without input power), over one steady
    period, ``events_per_period``, ``t_end_s`` (simulated, s),
    ``time_limit_s``, ``accepted_steps``, ``rejected_steps``, ``rhs_evals``, ``parameters``;
    and the stroboscopic samples ``strobe_t`` (s) and ``strobe`` (one row per sample, one
    column per name of ``relative_names``: ``v1`` m/s, and ``d`` = x2 - x1 m, ``v2`` m/s
    for the solenoid robot)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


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
