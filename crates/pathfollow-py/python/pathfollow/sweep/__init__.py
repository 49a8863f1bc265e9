"""Monte Carlo sweeps: ``pathfollow.sweep(scenario, samples, ...)`` and ``python -m
pathfollow.sweep``, on all cores of this machine (``engine="local"``, the engine of
``pathfollow sweep``) or on a Ray cluster (``engine="ray"``, :mod:`.ray_engine`).

Either way sample i's plant is drawn with a seed made of the sweep's seed and i only, the
finished samples are appended to ``samples.jsonl`` in the output folder as they come, a
rerun into the folder resumes (after Ctrl-C, a lost worker or a lost driver), and
``table.csv`` and ``sweep_summary.json`` are written by the library from the records:
byte-identical to ``pathfollow sweep`` with the same arguments and seed.
"""

from __future__ import annotations

import sys
import types

from .. import _native


class SweepResult:
    """What :func:`run` returns.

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


def _frame(columns, dataframe):
    if not dataframe:
        return columns
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)


def run(scenario, samples, *, seed=1, mass_range=None, motor_range=None, duration=None,
        criterion_rms=0.002, transversal_pole=None, out=None, engine="local", address=None,
        batch=None, progress=None, dataframe=True):
    """The Monte Carlo sweep of ``pathfollow sweep SCENARIO --samples N`` with the same
    options (``--seed``, ``--mass-range LO,HI``, ``--motor-range LO,HI``, ``--duration``,
    ``--criterion-rms``, ``--transversal-pole A``).

    Args:
        out: the sweep's folder (written and resumed as the command line does; needed by
            the Ray engine, which appends the samples there as they finish).
        engine: "local" (all cores here) or "ray".
        address: the Ray cluster's address ("HOST:PORT", "auto"; None: a cluster started
            for this sweep on this machine).
        batch: samples per Ray task (default: about 20 tasks per CPU of the cluster, at
            most 64 samples each).
        progress: ``progress(done, total)`` as samples finish.
    """
    if engine == "local":
        if address is not None or batch is not None:
            raise ValueError("address and batch are options of engine=\"ray\"")
        table, summary = _native.sweep(
            scenario, samples, seed=seed, mass_range=mass_range, motor_range=motor_range,
            duration=duration, criterion_rms=criterion_rms, transversal_pole=transversal_pole,
            out=None if out is None else str(out), progress=progress,
        )
    elif engine == "ray":
        from .ray_engine import run_on_ray

        table, summary = run_on_ray(
            dict(scenario=str(scenario) if not isinstance(scenario, _native.Scenario) else scenario.name,
                 samples=samples, seed=seed, mass_range=mass_range, motor_range=motor_range,
                 duration=duration, criterion_rms=criterion_rms, transversal_pole=transversal_pole),
            out=out, address=address, batch=batch, progress=progress,
        )
    else:
        raise ValueError(f"engine = {engine!r}: expected \"local\" or \"ray\"")
    return SweepResult(_frame(table, dataframe), summary)


class GridResult:
    """What :func:`grid` returns.

    Attributes:
        table: one row per grid point (its parameters, samples, successes, success rate,
            errors, the cross-track RMS after convergence: median, p95 and max, and its
            folder), as ``grid.csv`` holds it: a pandas DataFrame when pandas is installed,
            else a dict of lists.
        summary: ``grid_summary.json``: the grid and every point's sweep summary.
        points: every point's :class:`SweepResult`, in grid order.
    """

    def __init__(self, table, summary, points):
        self.table = table
        self.summary = summary
        self.points = points

    def __repr__(self):
        return f"GridResult({len(self.points)} points)"


def grid(scenarios, samples, *, transversal_poles=(), mass_ranges=(), motor_ranges=(), seed=1,
         duration=None, criterion_rms=0.002, out, engine="local", address=None, batch=None,
         progress=None, dataframe=True):
    """A grid study: the Cartesian product of ``scenarios`` × ``transversal_poles`` ×
    ``mass_ranges`` × ``motor_ranges`` (an empty list: the scenario's own gains or plant),
    each point a Monte Carlo sweep of ``samples`` samples — the sweep of ``pathfollow sweep
    SCENARIO --transversal-pole A --mass-range LO,HI --motor-range LO,HI`` with the same
    seed, written into ``out/points/NNN-…`` byte-identical to the command line's.

    Writes ``out/grid.json`` (a rerun with other lists is refused; the same lists resume),
    then ``grid.csv``, ``grid_summary.json`` and the success-rate heat map
    ``heatmap_success.{png,svg}`` (columns: the poles, else the mass ranges, else the motor
    ranges; rows: the other lists' combinations). On Ray every point's batches go out as
    one stream, so the cluster stays full to the end.

    Args:
        transversal_poles: rates a (1/s): the transversal law's roots all at −a.
        progress: ``progress(done, total)`` over all points' samples.
    """
    from pathlib import Path

    plan = _native.GridPlan(list(map(str, scenarios)), samples, transversal_poles=list(transversal_poles),
                            mass_ranges=[tuple(r) for r in mass_ranges],
                            motor_ranges=[tuple(r) for r in motor_ranges], seed=seed, duration=duration,
                            criterion_rms=criterion_rms)
    out = Path(out)
    points = plan.points
    args = [dict(scenario=p["scenario"], samples=samples, seed=seed, mass_range=p["mass_range"],
                 motor_range=p["motor_range"], duration=duration, criterion_rms=criterion_rms,
                 transversal_pole=p["transversal_pole"]) for p in points]
    # Every point's sweep is prepared (its scenario loaded and checked) before any file is
    # written or any sample run: a bad point is refused up front, not after the others ran.
    for a in args:
        a = dict(a)
        _native.SweepPlan(a.pop("scenario"), a.pop("samples"), **a)
    plan.start(str(out))
    dirs = [out / "points" / p["folder"] for p in points]
    if engine == "local":
        if address is not None or batch is not None:
            raise ValueError("address and batch are options of engine=\"ray\"")
        results = []
        for k, (a, d) in enumerate(zip(args, dirs)):
            tick = None if progress is None else (lambda done, _n, k=k: progress(k * samples + done, len(points) * samples))
            a = dict(a)
            results.append(_native.sweep(a.pop("scenario"), a.pop("samples"), **a, out=str(d), progress=tick))
    elif engine == "ray":
        from .ray_engine import run_sweeps_on_ray

        results = run_sweeps_on_ray(list(zip(args, dirs)), address=address, batch=batch, progress=progress)
    else:
        raise ValueError(f"engine = {engine!r}: expected \"local\" or \"ray\"")
    summary = plan.finish(str(out))
    rows = {k: [] for k in ("point", "scenario", "transversal_pole", "mass_range", "motor_range", "samples",
                            "successes", "success_rate", "errors", "rms_after_median", "rms_after_p95",
                            "rms_after_max", "folder")}
    for p in summary["points"]:
        s = p["summary"]
        rms = s["measures"].get("cross_track_rms_after", {})
        for key, value in (("point", p["index"]), ("scenario", p["scenario"]),
                           ("transversal_pole", p["transversal_pole"]), ("mass_range", p["mass_range"]),
                           ("motor_range", p["motor_range"]), ("samples", s["sweep"]["samples"]),
                           ("successes", s["successes"]), ("success_rate", s["success_rate"]),
                           ("errors", s["errors"]), ("rms_after_median", rms.get("median")),
                           ("rms_after_p95", rms.get("p95")), ("rms_after_max", rms.get("max")),
                           ("folder", p["folder"])):
            rows[key].append(value)
    sweeps = [SweepResult(_frame(t, dataframe), s) for t, s in results]
    return GridResult(_frame(rows, dataframe), summary, sweeps)


class _CallableModule(types.ModuleType):
    """``pathfollow.sweep(...)`` calls :func:`run`; ``pathfollow.sweep.run`` is the same."""

    def __call__(self, *args, **kwargs):
        return run(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
