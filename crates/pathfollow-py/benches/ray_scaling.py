"""How far the Ray driver of ``pathfollow.sweep`` scales, measured on a running cluster and
extrapolated on paper (issue 16):

* w — the CPU time of one sample (S3 at ±30 % masses, ±20 % motors: a 30 s run), from a
  batch run in this process;
* o — the fixed cost of one task on the workers (Ray's scheduling, the worker's call into
  Rust, the sweep prepared from its arguments), from a stream of empty batches;
* t_task, t_sample — the driver's own cost per finished task and per record appended,
  from the real driver loop (``ray_engine._drive``) fed by tasks that return ready-made
  records at once, for two batch sizes.

From these: the batch size b that keeps the workers' overhead o / (b w) below 1 % of the
work; how busy the driver is on a cluster of C CPUs, C (t_task / b + t_sample) / w, and
the C at which it saturates; and the wall time of 10⁶ samples on 100 nodes.

Run inside a network namespace with a head on 127.0.0.1 (README, "Sweeps on Ray"):

    python benches/ray_scaling.py --address 127.0.0.1:6399
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy
import ray

from pathfollow import _native
from pathfollow.sweep import ray_engine

PLAN = dict(scenario="S3", seed=1, mass_range=(0.7, 1.3), motor_range=(0.8, 1.2))


def sample_cpu_seconds(n=16):
    plan = _native.SweepPlan(PLAN["scenario"], n, **{k: v for k, v in PLAN.items() if k != "scenario"})
    t0 = time.process_time()
    plan.run_batch(list(range(n)))
    return (time.process_time() - t0) / n


def _ready_made(lines):
    return lines


def driver_costs(batch, tasks, lines_of_a_record):
    """The driver loop's wall time per task, for `tasks` tasks of `batch` ready-made records."""
    n = batch * tasks
    plan = _native.SweepPlan(PLAN["scenario"], n, **{k: v for k, v in PLAN.items() if k != "scenario"})
    with tempfile.TemporaryDirectory(prefix="pfscale.") as out:
        done = numpy.zeros(n, dtype=bool)
        done[plan.start(out)] = True
        remote = ray.remote(num_cpus=0.01)(_ready_made)
        payload = ray.put(lines_of_a_record * batch)
        pending = {remote.remote(payload): (0, numpy.arange(k * batch, (k + 1) * batch)) for k in range(tasks)}
        # Let every task finish first: what is timed is the driver's own work.
        ray.wait(list(pending), num_returns=len(pending))
        t0 = time.perf_counter()
        ray_engine._drive(pending, [(plan, out, done)], n, progress=lambda d, t: None)
        return (time.perf_counter() - t0) / tasks


def task_overhead(cpus, tasks):
    """The workers' fixed cost of one task: empty batches through the real task function."""
    task = ray.remote(num_cpus=1)(ray_engine._batch_task)
    args = dict(PLAN, samples=1)
    warm = [task.remote(dict(args), [], 1) for _ in range(2 * cpus)]
    ray.get(warm)
    t0 = time.perf_counter()
    ray.get([task.remote(dict(args), [], 1) for _ in range(tasks)])
    return cpus * (time.perf_counter() - t0) / tasks


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--address", required=True)
    p.add_argument("--nodes", type=int, default=100)
    p.add_argument("--cpus-per-node", type=int, default=32)
    p.add_argument("--samples", type=float, default=1e6)
    a = p.parse_args()
    ray.init(address=a.address, include_dashboard=False, log_to_driver=False)
    cpus = int(ray.cluster_resources().get("CPU", 1))
    w = sample_cpu_seconds()
    plan = _native.SweepPlan(PLAN["scenario"], 1, **{k: v for k, v in PLAN.items() if k != "scenario"})
    line = plan.run_batch([0])[0]
    o = task_overhead(cpus, 200)
    d1 = driver_costs(1, 4000, line)
    d64 = driver_costs(256, 400, line)
    t_sample = (d64 - d1) / 255
    t_task = d1 - t_sample
    print(f"this cluster: {cpus} CPUs ({os.cpu_count()} here)")
    print(f"w         = {w * 1e3:.1f} ms CPU per sample (S3, 30 s simulated)")
    print(f"o         = {o * 1e3:.2f} ms per task on the workers (scheduling, call, plan prepared)")
    print(f"driver    = {d1 * 1e3:.3f} ms per task of 1, {d64 * 1e3:.3f} ms per task of 256 records")
    print(f"            t_task = {t_task * 1e3:.3f} ms, t_sample = {t_sample * 1e6:.1f} µs"
          f" -> {1 / d1:.0f} tasks/s, {256 / d64:.0f} samples/s in batches of 256")
    c = a.nodes * a.cpus_per_node
    # The workers lose o per task: below 1 % of the work when b w >= 100 o.
    b_min = o / (0.01 * w)
    # The driver runs beside the work on its own CPU: it costs the cluster nothing until
    # its loop cannot keep up, at C_max = w / (t_task / b + t_sample) CPUs.
    print(f"cluster   = {a.nodes} nodes x {a.cpus_per_node} CPUs = {c} CPUs of this machine's speed")
    print(f"workers:  o / (b w) <= 1 % of the work needs b >= {b_min:.1f} samples a task")
    for b in sorted({max(1, int(b_min) + 1), 16, 64}):
        busy = c * (t_task / b + t_sample) / w
        c_max = w / (t_task / b + t_sample)
        wall = a.samples * w / c * (1 + o / (b * w))
        print(f"b = {b:3d}: workers' overhead {100 * o / (b * w):.2f} %, driver {100 * busy:.1f} % busy "
              f"(saturates at {c_max:,.0f} CPUs); {a.samples:.0e} samples: {a.samples / b:,.0f} tasks, "
              f"{wall:.0f} s of work on {c} CPUs")

if __name__ == "__main__":
    main()
