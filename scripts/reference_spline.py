#!/usr/bin/env python3
"""Independent witness for `pathfollow::path::spline`: the same interpolating spline
built by scipy's `make_interp_spline` (B-spline collocation), evaluated with its
derivatives.

The spline is one function of the cumulative chord length s (breakpoints
x_k = Σ_{i<k} ‖w_{i+1} − w_i‖, computed here from the waypoints), of odd degree
d = 2m + 1 with C^{d−1} continuity, and end conditions

    periodic  closed path (the first waypoint is appended if the last is not equal to it)
    natural   σ^(m+1) = … = σ^(2m) = 0 at both ends
    clamped   σ' given at both ends and σ^(m+1) = … = σ^(2m−1) = 0

Usage: a JSON request on stdin,

    {"waypoints": [[x, y, …], …], "degree": 5,
     "ends": "periodic" | "natural" | {"clamped": {"start": [...], "end": [...]}},
     "at": [s, …], "derivatives": 6}

prints {"knots": [x_0, …], "values": [[σ(s), σ'(s), …, σ^(derivatives)(s)] for s in at]}
(each σ^(i)(s) a list of coordinates). Run with `--demo` (or with a terminal on stdin) to
print the closed quintic through the S3 waypoints of SPEC-NOTES §4 at its knots.
"""

import json
import sys

import numpy as np
from scipy.interpolate import make_interp_spline


def knots_of(points):
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(chords)])


def build(waypoints, degree, ends):
    """The scipy spline and its breakpoints for a request's waypoints and ends."""
    points = np.asarray(waypoints, dtype=float)
    m = (degree - 1) // 2
    zero = np.zeros(points.shape[1])
    if ends == "periodic":
        # Same closure rule as the Rust side: a last point equal to the first (to 1e-12
        # of the bounding-box diagonal) is that point; otherwise the path closes back.
        scale = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
        if np.linalg.norm(points[-1] - points[0]) > 1e-12 * scale:
            points = np.vstack([points, points[:1]])
        points[-1] = points[0]
        bc = "periodic"
    elif ends == "natural":
        zeros = [(i, zero) for i in range(m + 1, 2 * m + 1)]
        bc = (zeros, zeros) if zeros else None
    else:
        clamped = ends["clamped"]
        zeros = [(i, zero) for i in range(m + 1, 2 * m)]
        bc = (
            [(1, np.asarray(clamped["start"], dtype=float))] + zeros,
            [(1, np.asarray(clamped["end"], dtype=float))] + zeros,
        )
    x = knots_of(points)
    return make_interp_spline(x, points, k=degree, bc_type=bc), x


def answer(request):
    spline, x = build(request["waypoints"], int(request["degree"]), request["ends"])
    at = np.asarray(request.get("at", x), dtype=float)
    orders = int(request.get("derivatives", 0))
    values = [
        [spline(s, nu=i).tolist() for i in range(orders + 1)] for s in at
    ]
    return {"knots": x.tolist(), "values": values}


def demo():
    t = 2.0 * np.pi * np.arange(15) / 14.0
    waypoints = np.stack(
        [0.45 + 0.12 * np.sin(2 * t), 0.15 * np.sin(t), 0.30 + 0.05 * np.cos(2 * t)], axis=1
    )
    spline, x = build(waypoints.tolist(), 5, "periodic")
    print("S3 closed quintic (scipy make_interp_spline, bc_type='periodic')")
    print(f"{'s':>10}  {'sigma':>40}  {'sigma prime':>40}")
    for s in x:
        p, d = spline(s), spline(s, nu=1)
        print(f"{s:10.6f}  {np.array2string(p, precision=6):>40}  "
              f"{np.array2string(d, precision=6):>40}")


def main():
    if "--demo" in sys.argv[1:] or sys.stdin.isatty():
        demo()
        return
    json.dump(answer(json.load(sys.stdin)), sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
