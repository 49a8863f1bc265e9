"""``python -m pathfollow.mujoco SCENARIO [--out DIR] [...]``: a torque-driven scenario
(Panda, UR5, Kinova, or a scenario file) with MuJoCo as the plant; writes what
``pathfollow run`` writes (timeseries.csv, path.csv, the report, summary.json last) into
DIR (default out/SCENARIO-mujoco) and prints the headline figures."""

from __future__ import annotations

import argparse
import sys


def _floats(text: str, count: int | None, what: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise SystemExit(f"error: {what} {text!r}: expected comma-separated numbers") from None
    if count is not None and len(values) != count:
        raise SystemExit(f"error: {what} {text!r}: expected {count} numbers, got {len(values)}")
    return values


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pathfollow.mujoco", description=__doc__)
    parser.add_argument("scenario", help="a torque-driven built-in (Panda, UR5, Kinova) or a scenario file")
    parser.add_argument("--out", help="output folder (default out/SCENARIO-mujoco)")
    parser.add_argument("--duration", type=float, help="simulated time (s), overrides the scenario's")
    parser.add_argument("--armature", default="0", help="MuJoCo joint armature (kg·m²; one or one per joint)")
    parser.add_argument("--damping", default="0", help="MuJoCo joint damping (N·m·s/rad)")
    parser.add_argument("--frictionloss", default="0", help="MuJoCo joint dry friction (N·m)")
    parser.add_argument("--push", help="FX,FY,FZ,T0,DURATION: a push on the tool (N; s)")
    parser.add_argument("--integrator", default="Euler", help="Euler (MuJoCo's default), RK4, implicitfast, implicit")
    parser.add_argument("--substeps", type=int, default=1, help="MuJoCo steps per control period")
    args = parser.parse_args(argv)

    from .. import errors
    from .loop import run_mujoco

    def effect(text, what):
        v = _floats(text, None, what)
        return v[0] if len(v) == 1 else v

    push = None
    if args.push:
        f = _floats(args.push, 5, "--push")
        push = (f[:3], f[3], f[4])
    out = args.out
    try:
        if out is None:
            from .. import Scenario

            out = f"out/{Scenario(args.scenario).name}-mujoco"
        print(f"running {args.scenario} on MuJoCo …", file=sys.stderr)
        r = run_mujoco(
            args.scenario,
            out=out,
            duration=args.duration,
            armature=effect(args.armature, "--armature"),
            damping=effect(args.damping, "--damping"),
            frictionloss=effect(args.frictionloss, "--frictionloss"),
            push=push,
            integrator=args.integrator,
            substeps=args.substeps,
        )
    except (errors.PathfollowError, ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    m = r.summary["measures"]
    ct = m["cross_track"]
    print(f"{r.summary['scenario']} on MuJoCo {r.summary['plant']['simulator'].split()[-1]}:")
    print(f"  cross-track RMS / max after convergence  {ct['rms_after'] * 1e3:.4g} / {ct['max_after'] * 1e3:.4g} mm")
    print(f"  joint-limit steps                        {m['joint_limit_violations']}")
    push_m = r.summary["extras"].get("push")
    if push_m:
        p = push_m["path"]
        back = "never" if p.get("recovery_time") is None else f"{p['recovery_time']:.3g} s"
        print(f"  push: largest distance from the path {p['max'] * 1e3:.4g} mm, back within 0.1 mm after {back}")
    print(f"  {r.real_time_factor:.1f}× real time ({r.wall_time:.2f} s for {r.sim_time:.1f} s)")
    print(f"wrote {out}/summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
