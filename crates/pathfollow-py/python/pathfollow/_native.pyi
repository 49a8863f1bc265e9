"""Type stubs of pathfollow._native (the PyO3 extension); docstrings in the extension."""

from collections.abc import Sequence
from os import PathLike
from typing import Any

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]

__version__: str

class Path:
    @staticmethod
    def spline(
        waypoints: ArrayLike,
        *,
        closed: bool = False,
        degree: int | None = None,
        ends: str | None = None,
        start_tangent: Sequence[float] | None = None,
        end_tangent: Sequence[float] | None = None,
        frame: str | None = None,
    ) -> Path: ...
    @staticmethod
    def circle(center: Sequence[float], radius: float, axis1: Sequence[float], axis2: Sequence[float], *, frame: str | None = None) -> Path: ...
    @staticmethod
    def ellipse(center: Sequence[float], u: Sequence[float], w: Sequence[float], *, frame: str | None = None) -> Path: ...
    @staticmethod
    def line(start: Sequence[float], end: Sequence[float], *, frame: str | None = None) -> Path: ...
    @staticmethod
    def load(file: str | PathLike[str]) -> Path: ...
    @staticmethod
    def parse(text: str, name: str = "<string>") -> Path: ...
    @property
    def dim(self) -> int: ...
    @property
    def length(self) -> float: ...
    @property
    def closed(self) -> bool: ...
    def sample(self, n: int = 64) -> dict[str, F64]: ...
    def project(self, points: ArrayLike) -> dict[str, F64]: ...
    def info(self, period: float = 0.001) -> dict[str, Any]: ...

class Scenario:
    def __init__(self, name_or_file: str | PathLike[str]) -> None: ...
    name: str
    description: str
    source: str
    is_simulation: bool
    duration: float
    period: float
    settle_time: float
    initial_q: F64
    initial_qd: F64
    joint_names: list[str]
    path: Path
    urdf_text: str
    tip_link: str | None
    tip_offset: tuple[float, float, float]
    locked: dict[str, float]
    gravity: float
    push: tuple[list[float], float, float] | None
    spec: dict[str, Any]
    def with_duration(self, duration: float) -> Scenario: ...
    def with_push(self, force: Sequence[float], start: float, duration: float) -> Scenario: ...

class Arm:
    def __init__(
        self,
        urdf: str,
        *,
        tip_link: str | None = None,
        tip_offset: Sequence[float] = (0.0, 0.0, 0.0),
        locked: dict[str, float] = ...,
        gravity: float = 9.81,
    ) -> None: ...
    dof: int
    joint_names: list[str]
    joint_limits: tuple[F64, F64]
    velocity_limits: F64
    input_limits: tuple[F64, F64]
    warnings: list[str]
    def mass_matrix(self, q: ArrayLike) -> F64: ...
    def bias(self, q: ArrayLike, qd: ArrayLike) -> F64: ...
    def gravity_torques(self, q: ArrayLike) -> F64: ...
    def tool_position(self, q: ArrayLike) -> F64: ...
    def jacobian(self, q: ArrayLike) -> F64: ...
    def jdot_qdot(self, q: ArrayLike, qd: ArrayLike) -> F64: ...

class Controller:
    def __init__(self, scenario: Scenario | str | PathLike[str], *, on_path: float = 1e-3, finish: tuple[str, float] | None = None) -> None: ...
    @staticmethod
    def for_urdf(
        urdf: Arm | str,
        path: Path,
        *,
        kind: str = "torque",
        tip_link: str | None = None,
        tip_offset: Sequence[float] = (0.0, 0.0, 0.0),
        locked: dict[str, float] = ...,
        gravity: float = 9.81,
        speed: float | None = None,
        rise_time: float | None = None,
        preferred_ranges: dict[str, tuple[float, float]] = ...,
        speed_pole: float | None = None,
        transversal_pole: float | None = None,
        rho: float | None = None,
        mu: float | None = None,
        internal_damping: float | None = None,
        velocity_pole: float | None = None,
        bias_speed: float | None = None,
        period: float | None = None,
        on_path: float = 1e-3,
        finish: tuple[str, float] | None = None,
    ) -> Controller: ...
    def initialize(self, q: ArrayLike, qd: ArrayLike) -> None: ...
    def step(self, t: float, q: ArrayLike, qd: ArrayLike, out: F64 | None = None) -> F64: ...
    status: str | None
    finished: bool
    cross_track: float
    travelled: float
    remaining: float
    dof: int
    inputs: int
    joint_names: list[str]
    kind: str
    channels: list[str]
    def set_speed_override(self, scale: float) -> None: ...
    def replay(self, t: ArrayLike, q: ArrayLike, qd: ArrayLike) -> tuple[F64, F64]: ...
    def report(self, out: F64 | None = None) -> F64: ...

def robot_urdf(name: str) -> str: ...
def builtins() -> list[str]: ...
def run(scenario: Scenario | str | PathLike[str], *, out: str | PathLike[str] | None = None) -> tuple[dict[str, F64], dict[str, Any]]: ...
def measure_log(
    scenario: Scenario | str | PathLike[str],
    *,
    t: ArrayLike,
    q: ArrayLike,
    qd: ArrayLike,
    y: ArrayLike,
    u_cmd: ArrayLike,
    u: ArrayLike,
    channels: ArrayLike,
    channel_names: Sequence[str],
    step_times: ArrayLike | None = None,
    plant: dict[str, Any] | None = None,
    out: str | PathLike[str] | None = None,
) -> dict[str, Any]: ...
def sweep(
    scenario: Scenario | str | PathLike[str],
    samples: int,
    *,
    seed: int = 1,
    mass_range: tuple[float, float] | None = None,
    motor_range: tuple[float, float] | None = None,
    duration: float | None = None,
    criterion_rms: float = 0.002,
    out: str | PathLike[str] | None = None,
    progress: Any = None,
    transversal_pole: float | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]: ...

class SweepPlan:
    def __init__(
        self,
        scenario: Scenario | str | PathLike[str],
        samples: int,
        *,
        seed: int = 1,
        mass_range: tuple[float, float] | None = None,
        motor_range: tuple[float, float] | None = None,
        duration: float | None = None,
        criterion_rms: float = 0.002,
        transversal_pole: float | None = None,
    ) -> None: ...
    samples: int
    header: dict[str, Any]
    def start(self, dir: str | PathLike[str]) -> list[int]: ...
    def run_batch(self, indices: Sequence[int]) -> list[str]: ...
    def append(self, dir: str | PathLike[str], lines: Sequence[str]) -> None: ...
    def append_text(self, dir: str | PathLike[str], text: str) -> None: ...
    def finish(self, dir: str | PathLike[str]) -> tuple[dict[str, Any], dict[str, Any]]: ...

class GridPlan:
    def __init__(
        self,
        scenarios: Sequence[str],
        samples: int,
        *,
        transversal_poles: Sequence[float] = (),
        mass_ranges: Sequence[tuple[float, float]] = (),
        motor_ranges: Sequence[tuple[float, float]] = (),
        seed: int = 1,
        duration: float | None = None,
        criterion_rms: float = 0.002,
    ) -> None: ...
    samples: int
    points: list[dict[str, Any]]
    def start(self, dir: str | PathLike[str]) -> None: ...
    def finish(self, dir: str | PathLike[str]) -> dict[str, Any]: ...
