"""The exceptions of vibrobot. Every error crosses from Rust as one of these (or as a
plain ``ValueError`` naming a bad argument of a study), never as a crash."""

from typing import Any, Optional


class ScenarioError(ValueError):
    """A scenario (file, dict, override or varied key) that is not valid.

    ``key`` is the scenario key the error is about (``"robot.m1"``), where there is one;
    ``value`` the value given there (the Python object where one was given, else its text).
    """

    def __init__(self, message: str, key: Optional[str] = None, value: Any = None) -> None:
        super().__init__(message, key, value)
        self.message = message
        self.key = key
        self.value = value

    def __str__(self) -> str:
        return self.message


class SimulationError(RuntimeError):
    """A simulation that failed: step size too small, step limit, chattering (Zeno), a
    non-finite or overflowing state.

    ``time`` is the simulated time of the failure, s (None for an invalid integrator
    option); ``guard`` the guard that chattered (``"clutch_lock"``), else None.
    """

    def __init__(self, message: str, time: Optional[float] = None, guard: Optional[str] = None) -> None:
        super().__init__(message, time, guard)
        self.message = message
        self.time = time
        self.guard = guard

    def __str__(self) -> str:
        return self.message


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`vibrobot.sweep`: the points under way finished, the rest were
    not started. ``table`` holds the finished rows (a :class:`vibrobot.Table`)."""

    def __init__(self, table: Any) -> None:
        super().__init__(table)
        self.table = table

    def __str__(self) -> str:
        return f"sweep interrupted after {self.table.rows} of {self.table.points} points; the finished rows are in .table"


class OptimizeInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`vibrobot.optimize`: the evaluations under way finished, no more
    were started. ``result`` holds the search so far (a :class:`vibrobot.Optimum` whose
    ``best`` is the best point found, ``stop`` = ``"interrupted"``)."""

    def __init__(self, result: Any) -> None:
        super().__init__(result)
        self.result = result

    def __str__(self) -> str:
        return f"optimisation interrupted after {self.result['evaluations']} evaluations; the best so far is in .result"
