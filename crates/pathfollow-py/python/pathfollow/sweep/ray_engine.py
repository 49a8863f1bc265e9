"""The sweep on a Ray cluster: samples in batches as Ray tasks (each batch one call into
Rust, rayon inside the task), results streamed back to the driver and appended to
``samples.jsonl`` as they finish, the table written by the library from the records.

A batch's records depend only on the sweep and its indices (sample i's seed is made of
the sweep's seed and i), so a task Ray retries after a lost worker, or one that ran twice,
gives the same lines; the driver keeps one record per index. After Ctrl-C, a lost worker
or a lost driver, running the same sweep into the same folder runs only what is missing.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from pathlib import Path

from .. import _native


class RayEngineError(RuntimeError):
    """The Ray cluster cannot run the sweep (unreachable, or its workers fail)."""


def _check_reachable(address: str) -> None:
    """Refuses an address nothing listens on, before Ray's own retries (minutes)."""
    if address in ("auto", "local"):
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit():
        raise RayEngineError(f"address {address!r}: expected HOST:PORT (or auto)")
    try:
        with socket.create_connection((host, int(port)), timeout=5):
            pass
    except OSError as e:
        raise RayEngineError(f"cannot reach the Ray cluster at {address}: {e}") from None


def _batch_task(plan_args, indices, threads):
    """One batch in a Ray worker: the sweep prepared there, the samples run in Rust."""
    os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    from pathfollow import _native as native

    return native.SweepPlan(plan_args.pop("scenario"), plan_args.pop("samples"), **plan_args).run_batch(indices)


def run_on_ray(plan_args: dict, *, out, address=None, batch=None, progress=None, cpus_per_task=1):
    import ray

    if out is None:
        raise ValueError("the Ray engine needs out=: the folder the samples are appended to")
    out = str(Path(out))
    args = dict(plan_args)
    plan = _native.SweepPlan(args.pop("scenario"), args.pop("samples"), **args)
    done = set(plan.start(out))  # refuses a folder of another sweep before any work
    total = plan.samples
    todo = [i for i in range(total) if i not in done]
    started_here = False
    if todo:
        if not ray.is_initialized():
            if address is not None:
                _check_reachable(address)
                ray.init(address=address, include_dashboard=False, log_to_driver=False)
            else:
                ray.init(include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
                started_here = True
        try:
            cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
            size = batch or max(1, min(64, len(todo) // (20 * cpus) or 1))
            task = ray.remote(num_cpus=cpus_per_task, max_retries=5)(_batch_task)
            pending = {
                task.remote(dict(plan_args), todo[k : k + size], cpus_per_task): todo[k : k + size]
                for k in range(0, len(todo), size)
            }
            t0 = time.monotonic()
            finished = 0
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                ref = ready[0]
                indices = pending.pop(ref)
                try:
                    lines = ray.get(ref)
                except ray.exceptions.RayTaskError as e:
                    raise RayEngineError(
                        f"a worker could not run samples {indices[0]}…{indices[-1]}: {e.cause if hasattr(e, 'cause') else e}"
                    ) from None
                fresh = [line for i, line in zip(indices, lines) if i not in done]
                plan.append(out, fresh)
                done.update(indices)
                finished += len(indices)
                rate = finished / max(time.monotonic() - t0, 1e-9)
                eta = (total - len(done)) / rate if rate > 0 else float("inf")
                if progress is not None:
                    progress(len(done), total)
                else:
                    print(f"\rsweep: {len(done)}/{total} samples, {rate:.1f}/s, ETA {eta:.0f} s",
                          end="", file=sys.stderr, flush=True)
            if progress is None:
                print(file=sys.stderr)
        finally:
            if started_here:
                ray.shutdown()
    return plan.finish(out)
