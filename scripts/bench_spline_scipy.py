#!/usr/bin/env python3
"""scipy's side of `cargo bench -p pathfollow --bench spline`: the time scipy's
`make_interp_spline` takes to build the same quintic splines through the same 1000
waypoints (the open walk with natural ends σ''' = σ'''' = 0, and the closed loop with
periodic ends), parametrized by the cumulative chord length as `pathfollow` does.

Prints the median and the quartiles of many timed builds (after warm-up), one line per
spline, in the same units as criterion's report. Usage:

    python3 scripts/bench_spline_scipy.py [--runs N] [--count W]

The waypoint formulas are those of crates/pathfollow/benches/spline.rs (`open_walk`,
`closed_loop`); keep the two in step.
"""

import argparse
import math
import statistics
import time

import numpy as np
from scipy.interpolate import make_interp_spline


def closed_loop(count):
    """A wavy closed loop of `count` waypoints (distinct, uneven chords)."""
    out = []
    for k in range(count):
        t = 2.0 * math.pi * k / count
        r = 1.0 + 0.2 * math.sin(7.0 * t)
        out.append((r * math.cos(t), r * math.sin(t), 0.3 * math.cos(5.0 * t)))
    return np.array(out)


def open_walk(count):
    """An open helix-like walk of `count` waypoints."""
    out = []
    for k in range(count):
        t = 0.05 * k
        out.append((math.cos(t) + 0.01 * k, math.sin(t), 0.002 * k + 0.1 * math.sin(3.0 * t)))
    return np.array(out)


def chord_knots(points):
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(chords)])


def build_open(points):
    """Natural quintic: σ''' = σ'''' = 0 at both ends (what SplineOptions::open() asks)."""
    zero = np.zeros(points.shape[1])
    bc = ([(3, zero), (4, zero)], [(3, zero), (4, zero)])
    return make_interp_spline(chord_knots(points), points, k=5, bc_type=bc)


def build_closed(points):
    """Periodic quintic through the loop, closed back to the first waypoint."""
    closed = np.vstack([points, points[:1]])
    return make_interp_spline(chord_knots(closed), closed, k=5, bc_type="periodic")


def timed(build, points, runs):
    """Median and quartiles (seconds) of `runs` builds, after a warm-up."""
    for _ in range(max(10, runs // 10)):
        build(points)
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        build(points)
        samples.append(time.perf_counter() - start)
    q = statistics.quantiles(samples, n=4)
    return q[0], statistics.median(samples), q[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=2000, help="timed builds per spline")
    parser.add_argument("--count", type=int, default=1000, help="waypoints")
    args = parser.parse_args()
    # The chord-length knots are part of the build on both sides.
    for name, build, points in [
        ("build_{}_quintic_open".format(args.count), build_open, open_walk(args.count)),
        ("build_{}_quintic_closed".format(args.count), build_closed, closed_loop(args.count)),
    ]:
        lo, mid, hi = timed(build, points, args.runs)
        print(
            "scipy/{:<28} median {:8.1f} µs  (quartiles {:.1f} … {:.1f} µs, {} runs)".format(
                name, mid * 1e6, lo * 1e6, hi * 1e6, args.runs
            )
        )


if __name__ == "__main__":
    main()
