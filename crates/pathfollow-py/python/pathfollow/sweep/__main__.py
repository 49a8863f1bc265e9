"""``python -m pathfollow.sweep SCENARIO --samples N [...] [--engine local|ray] [--address
ADDR]``: the Monte Carlo sweep of ``pathfollow sweep`` (the same options and files) on
all cores or on a Ray cluster.

``python -m pathfollow.sweep grid SCENARIO... --samples N [--transversal-pole A,B,...]
[--mass-range LO,HI]... [--motor-range LO,HI]... [...]``: a grid study, the Cartesian
product of the lists, each point such a sweep (:func:`pathfollow.sweep.grid`)."""

from __future__ import annotations

import argparse
import sys


def _range(text):
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected LO,HI") from None
    return (lo, hi)


def _numbers(text):
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected numbers separated by commas") from None


class _Progress:
    """``progress(done, total)`` printing the samples done, the rate and the ETA on one
    line of stderr (the Ray engine's driver prints the same line itself)."""

    def __init__(self):
        import time

        self._clock = time.monotonic
        self._start = None
        self._first = 0

    def __call__(self, done, total):
        now = self._clock()
        if self._start is None:
            self._start, self._first = now, done
        rate = (done - self._first) / max(now - self._start, 1e-9)
        eta = (total - done) / rate if rate > 0 else float("inf")
        print(f"\rsweep: {done}/{total} samples, {rate:.1f}/s, ETA {eta:.0f} s", end="", file=sys.stderr, flush=True)
        if done >= total:
            print(file=sys.stderr)


def _engine_options(p):
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--duration", type=float)
    p.add_argument("--criterion-rms", type=float, default=0.002)
    p.add_argument("--engine", choices=["local", "ray"], default="local")
    p.add_argument("--address", help="a Ray cluster's address (HOST:PORT or auto); default: one started here")
    p.add_argument("--batch", type=int, help="samples per Ray task")


def grid_main(argv) -> int:
    p = argparse.ArgumentParser(prog="python -m pathfollow.sweep grid",
                                description="A grid study: the Cartesian product of the lists, each point a sweep.")
    p.add_argument("scenarios", nargs="+")
    p.add_argument("--samples", type=int, required=True, help="samples per grid point")
    p.add_argument("--transversal-pole", type=_numbers, default=[], metavar="A,B,...",
                   help="rates a (1/s): the transversal law's roots at -a")
    p.add_argument("--mass-range", type=_range, action="append", default=[], help="LO,HI (repeat for a list)")
    p.add_argument("--motor-range", type=_range, action="append", default=[], help="LO,HI (repeat for a list)")
    p.add_argument("--out", required=True, help="the grid's folder")
    _engine_options(p)
    a = p.parse_args(argv)

    from .. import errors
    from . import grid
    from .ray_engine import RayEngineError

    try:
        r = grid(a.scenarios, a.samples, transversal_poles=a.transversal_pole, mass_ranges=a.mass_range,
                 motor_ranges=a.motor_range, seed=a.seed, duration=a.duration, criterion_rms=a.criterion_rms,
                 out=a.out, engine=a.engine, address=a.address, batch=a.batch, dataframe=False,
                 progress=_Progress() if a.engine == "local" else None)
    except (errors.PathfollowError, ValueError, FileNotFoundError, RayEngineError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for pt in r.summary["points"]:
        s = pt["summary"]
        print(f"{pt['folder']}: {s['successes']}/{s['sweep']['samples']} successes ({s['success_rate'] * 100:.1f} %)")
    print(f"wrote {a.out}/{{grid.csv, grid_summary.json, heatmap_success.{{png,svg}}}}")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["grid"]:
        return grid_main(argv[1:])
    p = argparse.ArgumentParser(prog="python -m pathfollow.sweep", description=__doc__)
    p.add_argument("scenario")
    p.add_argument("--samples", type=int, required=True)
    p.add_argument("--mass-range", type=_range)
    p.add_argument("--motor-range", type=_range)
    p.add_argument("--transversal-pole", type=float, metavar="A")
    p.add_argument("--out", help="the sweep's folder (default out/sweep-SCENARIO)")
    _engine_options(p)
    a = p.parse_args(argv)

    from .. import Scenario, errors
    from . import run
    from .ray_engine import RayEngineError

    try:
        out = a.out or f"out/sweep-{Scenario(a.scenario).name}"
        r = run(a.scenario, a.samples, seed=a.seed, mass_range=a.mass_range, motor_range=a.motor_range,
                duration=a.duration, criterion_rms=a.criterion_rms, transversal_pole=a.transversal_pole,
                out=out, engine=a.engine, progress=_Progress() if a.engine == "local" else None,
                address=a.address, batch=a.batch, dataframe=False)
    except (errors.PathfollowError, ValueError, FileNotFoundError, RayEngineError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    s = r.summary
    print(f"{s['successes']}/{s['sweep']['samples']} successes ({s['success_rate'] * 100:.1f} %); wrote {out}/table.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
