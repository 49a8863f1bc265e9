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
        criterion_rms=0.002, out=None, engine="local", address=None, batch=None,
        progress=None, dataframe=True):
    """The Monte Carlo sweep of ``pathfollow sweep SCENARIO --samples N`` with the same
    options (``--seed``, ``--mass-range LO,HI``, ``--motor-range LO,HI``, ``--duration``,
    ``--criterion-rms``).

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
            duration=duration, criterion_rms=criterion_rms,
            out=None if out is None else str(out), progress=progress,
        )
    elif engine == "ray":
        from .ray_engine import run_on_ray

        table, summary = run_on_ray(
            dict(scenario=str(scenario) if not isinstance(scenario, _native.Scenario) else scenario.name,
                 samples=samples, seed=seed, mass_range=mass_range, motor_range=motor_range,
                 duration=duration, criterion_rms=criterion_rms),
            out=out, address=address, batch=batch, progress=progress,
        )
    else:
        raise ValueError(f"engine = {engine!r}: expected \"local\" or \"ray\"")
    return SweepResult(_frame(table, dataframe), summary)


class _CallableModule(types.ModuleType):
    """``pathfollow.sweep(...)`` calls :func:`run`; ``pathfollow.sweep.run`` is the same."""

    def __call__(self, *args, **kwargs):
        return run(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
