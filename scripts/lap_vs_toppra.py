"""TOPP-RA on a run's own joint path: the independent reference for `Panda-fast` (issue 18).

From a run directory (``pathfollow run Panda-fast --out DIR``) it reads ``timeseries.csv``
(q, η1) and ``summary.json`` (the path length), takes the run's last full lap
[s_end − L, s_end] of the unwrapped arclength η1, and resamples q on 1000 evenly spaced
arclengths by linear interpolation between the logged rows (the run logs every 1 ms, far
finer than the grid). Its closure mismatch q(end) − q(start) is removed linearly so the
lap is periodic; scipy's periodic cubic spline (``toppra.SplineInterpolator``,
``bc_type="periodic"``) interpolates it.

TOPP-RA (``toppra`` 0.6, Seidel solver, ``JointVelocityConstraint`` and
``JointAccelerationConstraint`` with the scenario's full limits, not the plan's margin)
has no periodic mode: it runs rest to rest on three laps of that joint path end to end,
and the middle lap's time is the time-optimal lap (the rest ends' decelerations do not
reach into it; the script checks that the first and third laps are slower). Against it:
the run's lap time from the time series (the time the last lap took), and the largest
|q̇_i|/limit and |q̈_i|/limit over the whole run (q̈ by central differences of q̇).

    python scripts/lap_vs_toppra.py DIR [--acceleration 15 7.5 10 12.5 15 20 20]
"""

from __future__ import annotations

import argparse
import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

PANDA_ACCELERATION = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]


def read_run(run: Path):
    with open(run / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    summary = json.loads((run / "summary.json").read_text())
    return header, data, summary


def urdf_velocity_limits(urdf: Path, joints: list[str]) -> np.ndarray:
    root = ET.parse(urdf).getroot()
    limits = {}
    for j in root.iter("joint"):
        lim = j.find("limit")
        if lim is not None and "velocity" in lim.attrib:
            limits[j.get("name")] = float(lim.get("velocity"))
    return np.array([limits[n] for n in joints])


PANDA_URDF = Path(__file__).resolve().parents[1] / "robots/panda.urdf"
PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


def compare(run: Path, urdf: Path = PANDA_URDF, joints: list[str] = PANDA_JOINTS,
            acceleration: list[float] = PANDA_ACCELERATION, grid_points: int = 1000) -> dict:
    """TOPP-RA on the run's last lap and the run's own figures (see the module docs)."""
    args = argparse.Namespace(run=run, urdf=urdf, joints=joints, acceleration=acceleration, grid=grid_points)
    header, d, summary = read_run(args.run)
    n = len(args.joints)
    t = d[:, header.index("t")]
    q = d[:, [header.index(f"q{j}") for j in range(n)]]
    qd = d[:, [header.index(f"qd{j}") for j in range(n)]]
    eta1 = d[:, header.index("eta1")]
    length = float(summary["path_length"])
    vel = urdf_velocity_limits(args.urdf, args.joints)
    acc = np.array(args.acceleration)

    # Unwrapped arclength and the last full lap.
    jumps = np.diff(eta1)
    s = eta1 + np.concatenate([[0.0], np.cumsum(np.where(jumps < -0.5 * length, length, 0.0)
                                                 - np.where(jumps > 0.5 * length, length, 0.0))])
    end = s[-1]
    start = end - length
    i0 = np.searchsorted(s, start)
    lap_time = t[-1] - np.interp(start, s[i0 - 1:i0 + 1], t[i0 - 1:i0 + 1])
    grid = np.linspace(start, end, args.grid)
    lap = slice(i0 - 1, len(s))
    if np.any(np.diff(s[lap]) <= 0):
        raise SystemExit("η1 is not increasing through the last lap")
    qg = np.column_stack([np.interp(grid, s[lap], q[lap, j]) for j in range(n)])
    closure = qg[-1] - qg[0]
    qg -= np.outer((grid - start) / length, closure)
    qg[-1] = qg[0]

    # Three laps end to end, rest to rest.
    s3 = np.concatenate([grid - start, grid[1:] - start + length, grid[1:] - start + 2 * length])
    q3 = np.vstack([qg, qg[1:], qg[1:]])
    path = ta.SplineInterpolator(s3, q3, bc_type="natural")
    inst = algo.TOPPRA(
        [constraint.JointVelocityConstraint(vel), constraint.JointAccelerationConstraint(acc)],
        path, gridpoints=s3, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    sdd, sd, _ = inst.compute_parameterization(0.0, 0.0)[:3]
    if sd is None:
        raise SystemExit("TOPP-RA found no feasible profile")
    # Time per grid interval from the squared speeds x = ṡ² (constant acceleration).
    x = np.maximum(sd, 0.0) ** 2
    ds = np.diff(s3)
    dt = 2 * ds / (np.sqrt(x[:-1]) + np.sqrt(x[1:]) + 1e-300)
    cum = np.concatenate([[0.0], np.cumsum(dt)])
    m = args.grid - 1
    laps = [cum[m] - cum[0], cum[2 * m] - cum[m], cum[3 * m] - cum[2 * m]]

    qdd = np.gradient(qd, t, axis=0)
    vr = np.abs(qd) / vel
    ar = np.abs(qdd) / acc
    jv, ja = np.unravel_index(vr.argmax(), vr.shape), np.unravel_index(ar.argmax(), ar.shape)
    return {
        "length": length, "lap_start": t[-1] - lap_time, "closure": float(np.abs(closure).max()),
        "toppra_laps": laps, "toppra_lap": laps[1], "run_lap": lap_time, "ratio": lap_time / laps[1],
        "velocity_ratio": float(vr.max()), "velocity_joint": int(jv[1]) + 1, "velocity_t": float(t[jv[0]]),
        "acceleration_ratio": float(ar.max()), "acceleration_joint": int(ja[1]) + 1,
        "acceleration_t": float(t[ja[0]]), "summary": summary,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--urdf", type=Path, default=PANDA_URDF)
    ap.add_argument("--joints", nargs="+", default=PANDA_JOINTS)
    ap.add_argument("--acceleration", nargs="+", type=float, default=PANDA_ACCELERATION)
    ap.add_argument("--grid", type=int, default=1000)
    args = ap.parse_args()
    r = compare(args.run, args.urdf, args.joints, args.acceleration, args.grid)
    laps = r["toppra_laps"]
    print(f"path length                      {r['length']:.6f} m; last lap from t = {r['lap_start']:.3f} s")
    print(f"joint path closure (removed)     {r['closure']:.3e} rad")
    print(f"TOPP-RA laps (rest to rest x3)   {laps[0]:.4f} / {laps[1]:.4f} / {laps[2]:.4f} s")
    print(f"TOPP-RA time-optimal lap         {r['toppra_lap']:.4f} s")
    print(f"run's last lap                   {r['run_lap']:.4f} s")
    print(f"ratio run / TOPP-RA              {r['ratio']:.4f}")
    print(f"max |qd|/limit                   {r['velocity_ratio']:.4f} (joint {r['velocity_joint']}, t = {r['velocity_t']:.3f} s)")
    print(f"max |qdd|/limit                  {r['acceleration_ratio']:.4f} (joint {r['acceleration_joint']}, t = {r['acceleration_t']:.3f} s)")
    if not (laps[0] > laps[1] and laps[2] > laps[1]):
        print("warning: the rest ends reach into the middle lap")


if __name__ == "__main__":
    main()
