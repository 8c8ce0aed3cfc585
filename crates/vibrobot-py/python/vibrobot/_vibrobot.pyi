"""Type stubs of the native module (Rust, pyo3). Units are SI throughout."""

from os import PathLike
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .results import RunResult

__version__: str
STEADY_DEFAULTS: Dict[str, Any]

ScalarValue = Union[bool, int, float, str]

class Scenario:
    """A validated scenario: the robot (``robot.kind``), its parameters, the integrator and
    output settings. Keys, units, defaults and valid ranges: :func:`keys`."""

    @staticmethod
    def load(path: Union[str, PathLike[str]], set: Union[None, str, Sequence[str]] = None) -> Scenario:
        """Reads a scenario file (TOML); ``set``: ``section.key=value`` overrides as ``--set``
        (one string or a list of them)."""
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """Parses scenario text (TOML)."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Scenario:
        """From sections (``{"robot": {"kind": "solenoid"}}``) or dotted keys
        (``{"robot.kind": "solenoid", "excitation.frequency_hz": 9.0}``)."""
    def with_(self, overrides: Optional[Mapping[str, ScalarValue]] = None, /, **kwargs: ScalarValue) -> Scenario:
        """A copy with typed overrides, e.g. ``s.with_({"excitation.frequency_hz": 9})`` (Hz)."""
    def to_toml(self) -> str:
        """``robot.kind`` and every key given, as TOML."""
    def to_dict(self) -> Dict[str, ScalarValue]:
        """Every key given by dotted path, ``robot.kind`` first."""
    @property
    def kind(self) -> str:
        """``robot.kind``: ``"centrifugal"`` or ``"solenoid"``."""
    @property
    def is_multibody(self) -> bool:
        """Whether ``robot.model`` is ``"multibody"``."""
    @property
    def t_end_s(self) -> float:
        """``simulation.t_end_s``: simulated time, s."""
    def run(self, *, t_eval: Optional[npt.ArrayLike] = None) -> RunResult:
        """Runs from rest over ``[0, simulation.t_end_s]`` (lumped or multibody model), or from
        the ``initial.*`` state over ``[initial.t_s, initial.t_s + simulation.t_end_s]``,
        sampled at ``output.sample_hz``, or at the times ``t_eval`` (s: finite, increasing,
        within the span; lumped model only) from the dense output; raises ScenarioError or
        SimulationError."""
    def __eq__(self, other: object) -> bool: ...

def keys() -> List[Dict[str, str]]:
    """Every scenario key: ``path``, ``unit``, ``default``, ``valid`` (range) and ``meaning``."""

def steady(
    scenario: Scenario, tol: float, periods: int, state_tol: float, max_multiple: int, full: bool
) -> Dict[str, Any]: ...
def sweep(
    scenario: Scenario,
    axes: List[Tuple[str, Sequence[float]]],
    points: Optional[List[int]],
    threads: Optional[int],
    progress: Optional[Callable[[int, int], Any]],
    tol: float,
    periods: int,
    state_tol: float,
    max_multiple: int,
    full: bool,
) -> Tuple[Dict[str, Any], int, Optional[BaseException]]: ...
def bifurcation(
    scenario: Scenario,
    key: str,
    values: Sequence[float],
    skip: int,
    samples: int,
    continuation: bool,
) -> Tuple[List[str], npt.NDArray[np.float64], List[Optional[str]]]: ...
def orbit(
    scenario: Scenario, multiple: Optional[int], tol: float, shooting: str, guess: str
) -> Tuple[Dict[str, Any], Dict[str, npt.NDArray[np.float64]]]: ...
def continuation(
    scenario: Scenario, key: str, range: Tuple[float, float], multiple: Optional[int], max_step: float, depth: int
) -> Tuple[List[str], List[Dict[str, Any]]]: ...
def doubling_curves(
    scenario: Scenario,
    first: Tuple[str, float, float],
    second: Tuple[str, float, float],
    multiple: Optional[int],
    max_step: float,
) -> Tuple[List[str], float, Dict[str, Any], List[Dict[str, Any]], List[str]]: ...
def optimize(
    scenario: Scenario,
    vary: List[Tuple[str, float, float]],
    objective: str,
    constraints: List[str],
    seed: int,
    evaluations: int,
    polish: int,
    threads: Optional[int],
    progress: Optional[Callable[[int, int], Any]],
    tol: float,
    periods: int,
    state_tol: float,
    max_multiple: int,
    full: bool,
) -> Tuple[Dict[str, Any], str, bool]: ...
def fit(
    scenario: Scenario,
    vary: List[Tuple[str, float, float]],
    trace: Optional[str],
    points: Optional[str],
    origin: str,
    starts: int,
    seed: int,
) -> Tuple[Dict[str, Any], Scenario, Optional[Dict[str, npt.NDArray[np.float64]]]]: ...
