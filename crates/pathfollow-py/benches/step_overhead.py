"""What a control step costs when called from Python, against the same step in Rust.

For each controller (the built-in S3, a planar 3-joint arm on a path in R², and Panda,
the torque-driven 7-joint arm), the states of the library's own run of the scenario are
replayed twice, alternately, on fresh controllers: once by `Controller.replay` (the loop
and the clock in Rust, around the Rust step alone) and once by a Python loop calling
`Controller.step(t, q, qd, out)` with `time.perf_counter_ns` around each call. The
figure is the difference of the medians; the goal (issue 15) is ≤ 2 µs.

Run: python benches/step_overhead.py [--rounds 5]
"""

import argparse
import time

import numpy as np

import pathfollow as pf


def states(name):
    ts = pf.run(name, dataframe=False).timeseries
    n = sum(1 for k in ts if k.startswith("qd"))
    q = np.column_stack([ts[f"q{i}"] for i in range(n)])
    qd = np.column_stack([ts[f"qd{i}"] for i in range(n)])
    return ts["t"], q, qd


def python_loop(name, t, q, qd):
    c = pf.Controller(name)
    out = np.empty(c.inputs)
    times = np.empty(len(t))
    clock = time.perf_counter_ns
    step = c.step
    for k in range(len(t)):
        start = clock()
        step(t[k], q[k], qd[k], out)
        times[k] = clock() - start
    return times * 1e-9


def rust_loop(name, t, q, qd):
    return pf.Controller(name).replay(t, q, qd)[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--scenarios", default="S3,Panda")
    args = parser.parse_args()
    for name in args.scenarios.split(","):
        t, q, qd = states(name)
        rust, py = [], []
        for _ in range(args.rounds):
            rust.append(np.median(rust_loop(name, t, q, qd)))
            py.append(np.median(python_loop(name, t, q, qd)))
        r, p = np.median(rust) * 1e6, np.median(py) * 1e6
        print(
            f"{name}: {len(t)} steps × {args.rounds} rounds; median step in Rust {r:.2f} µs, "
            f"called from Python {p:.2f} µs: +{p - r:.2f} µs "
            f"(rounds: Rust {', '.join(f'{x * 1e6:.2f}' for x in rust)}; Python {', '.join(f'{x * 1e6:.2f}' for x in py)})"
        )


if __name__ == "__main__":
    main()
