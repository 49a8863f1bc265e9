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
* :func:`sweep` — the Monte Carlo sweep of ``pathfollow sweep``, the same files;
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
from ._native import sweep as _sweep_native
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


class SweepResult:
    """What :func:`sweep` returns.

    Attributes:
        table: one row per sample — index, seed, success, error and the measures: a pandas
            DataFrame when pandas is installed, else a dict of lists and arrays.
        summary: the summary as ``sweep_summary.json`` holds it (success rate, per-measure
            statistics, the sweep's header).
    """

    def __init__(self, table, summary):
        self.table = table
        self.summary = summary

    def __repr__(self):
        s = self.summary
        return f"SweepResult({s['successes']}/{s['sweep']['samples']} successes)"


def sweep(scenario, samples, *, seed=1, mass_range=None, motor_range=None, duration=None,
          criterion_rms=0.002, out=None, progress=None, dataframe=True):
    """The Monte Carlo sweep of ``pathfollow sweep SCENARIO --samples N`` with the same
    options (``--seed``, ``--mass-range LO,HI``, ``--motor-range LO,HI``, ``--duration``,
    ``--criterion-rms``), on all cores. With ``out``, writes and resumes the folder as the
    command line does: ``table.csv`` and ``sweep_summary.json`` are byte-identical to its.
    ``progress(done, total)`` is called as samples finish; Ctrl-C raises KeyboardInterrupt
    (the finished samples stay in ``out`` for a resume).
    """
    table, summary = _sweep_native(
        scenario, samples, seed=seed, mass_range=mass_range, motor_range=motor_range,
        duration=duration, criterion_rms=criterion_rms,
        out=None if out is None else str(out), progress=progress,
    )
    return SweepResult(_frame(table) if dataframe else table, summary)
