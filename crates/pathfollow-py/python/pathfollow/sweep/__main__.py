"""``python -m pathfollow.sweep SCENARIO --samples N [...] [--engine local|ray] [--address
ADDR]``: the Monte Carlo sweep of ``pathfollow sweep`` (the same options and files) on
all cores or on a Ray cluster."""

from __future__ import annotations

import argparse
import sys


def _range(text):
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected LO,HI") from None
    return (lo, hi)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m pathfollow.sweep", description=__doc__)
    p.add_argument("scenario")
    p.add_argument("--samples", type=int, required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--mass-range", type=_range)
    p.add_argument("--motor-range", type=_range)
    p.add_argument("--duration", type=float)
    p.add_argument("--criterion-rms", type=float, default=0.002)
    p.add_argument("--out", help="the sweep's folder (default out/sweep-SCENARIO)")
    p.add_argument("--engine", choices=["local", "ray"], default="local")
    p.add_argument("--address", help="a Ray cluster's address (HOST:PORT or auto); default: one started here")
    p.add_argument("--batch", type=int, help="samples per Ray task")
    a = p.parse_args(argv)

    from .. import Scenario, errors
    from . import run
    from .ray_engine import RayEngineError

    try:
        out = a.out or f"out/sweep-{Scenario(a.scenario).name}"
        r = run(a.scenario, a.samples, seed=a.seed, mass_range=a.mass_range, motor_range=a.motor_range,
                duration=a.duration, criterion_rms=a.criterion_rms, out=out, engine=a.engine,
                address=a.address, batch=a.batch, dataframe=False)
    except (errors.PathfollowError, ValueError, FileNotFoundError, RayEngineError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    s = r.summary
    print(f"{s['successes']}/{s['sweep']['samples']} successes ({s['success_rate'] * 100:.1f} %); wrote {out}/table.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
