"""pathfollow: path following for robot arms — untimed, robust to model error, with the
redundant joints kept away from their limits (transverse feedback linearization on the
arclength η and the cross-track errors ξ of a spline through waypoints).

numpy in and out:

* :class:`Path` — a spline through waypoints or an analytic curve: ``sample``,
  ``project``, ``info``;
* :class:`Scenario` — a built-in (:func:`builtins`) or a scenario file;
* :class:`Controller` — ``step(t, q, qd) -> u`` in your own loop, from a scenario or
  from a URDF, a path and options;
* :class:`Arm` — a URDF arm's M, bias, J, J̇q̇;
* :func:`run` — the library's simulation of a scenario: the time series and the summary;
* :func:`sweep` — the Monte Carlo sweep of ``pathfollow sweep`` (the same files), on all
  cores or on a Ray cluster (:mod:`pathfollow.sweep`); ``sweep.grid`` — grid studies,
  each point such a sweep;
* :mod:`pathfollow.mujoco` — the same controllers closing the loop on MuJoCo.

Errors are the exceptions of :mod:`pathfollow.errors`.
"""

from . import errors
from ._native import (
    Arm,
    Controller,
    Path,
    Scenario,
    __version__,
    builtins,
    measure_log,
    robot_urdf,
)
from ._native import run as _run_native
from .errors import (
    ModelError,
    PathError,
    PathfollowError,
    RunError,
    SingularConfiguration,
    SpecError,
    StepError,
    UrdfError,
)

__all__ = [
    "Arm",
    "Controller",
    "Path",
    "RunResult",
    "Scenario",
    "__version__",
    "builtins",
    "errors",
    "measure_log",
    "robot_urdf",
    "run",
    "sweep",
    "SweepResult",
    "ModelError",
    "PathError",
    "PathfollowError",
    "RunError",
    "SingularConfiguration",
    "SpecError",
    "StepError",
    "UrdfError",
]


class RunResult:
    """What :func:`run` returns.

    Attributes:
        timeseries: the columns of ``timeseries.csv`` (t, q*, qd*, y*, u_cmd*, u*, the
            controller's channels): a pandas DataFrame when pandas is installed, else a
            dict of numpy arrays.
        summary: the summary as ``summary.json`` holds it (a dict).
    """

    def __init__(self, timeseries, summary):
        self.timeseries = timeseries
        self.summary = summary

    def __repr__(self):
        name = self.summary.get("scenario", "?")
        return f"RunResult({name!r}, {self.summary.get('control_steps', 0)} steps)"


def _frame(columns):
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)


def run(scenario, *, out=None, dataframe=True):
    """Runs a scenario (a :class:`Scenario`, a built-in name or a scenario file) in the
    library's simulator, as ``pathfollow run`` does; with ``out``, writes the same folder.

    Returns a :class:`RunResult`: the time series (a DataFrame when pandas is installed and
    ``dataframe`` is true, else a dict of arrays) and the summary dict.
    """
    columns, summary = _run_native(scenario, out=None if out is None else str(out))
    return RunResult(_frame(columns) if dataframe else columns, summary)


# Last: pathfollow.sweep is a module that is also called as a function.
from . import sweep  # noqa: E402
from .sweep import SweepResult  # noqa: E402
