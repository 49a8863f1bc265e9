"""How much faster than real time the MuJoCo Panda loop runs (issue 15's goal: ≥ 20×):
the built-in Panda, 12 s at 1 kHz, MuJoCo's default integrator (semi-implicit Euler; --integrator
RK4 for the other), the controller called from Python,
logging every step — `pathfollow.mujoco.run_mujoco` as the tests and the command line
run it, without writing files. Median over the rounds.

Run: python benches/mujoco_realtime.py [--rounds 5] [--scenario Panda]
"""

import argparse

import numpy as np

from pathfollow.mujoco import run_mujoco


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--scenario", default="Panda")
    parser.add_argument("--integrator", default="Euler")
    args = parser.parse_args()
    factors, steps = [], []
    for _ in range(args.rounds):
        r = run_mujoco(args.scenario, integrator=args.integrator)
        factors.append(r.real_time_factor)
        steps.append(np.median(r.arrays["step_times"]) * 1e6)
    print(
        f"{args.scenario} on MuJoCo ({args.integrator}): {r.sim_time:.0f} s simulated; real-time factor median {np.median(factors):.1f}× "
        f"(rounds {', '.join(f'{f:.1f}' for f in factors)}); controller step median {np.median(steps):.2f} µs"
    )


if __name__ == "__main__":
    main()
