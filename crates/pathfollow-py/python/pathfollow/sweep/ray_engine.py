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

import numpy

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

    plan = native.SweepPlan(plan_args.pop("scenario"), plan_args.pop("samples"), **plan_args)
    # One text per batch: the driver appends it as it comes, without a parse per record.
    return "".join(plan.run_batch(indices))


def _connect(address):
    """Connects to the cluster at ``address`` (or starts one here); True if started here."""
    import ray

    if ray.is_initialized():
        return False
    if address is not None:
        _check_reachable(address)
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
        return False
    ray.init(include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    return True


def run_sweeps_on_ray(sweeps, *, address=None, batch=None, progress=None, cpus_per_task=1):
    """Runs several sweeps, each ``(plan_args, out)``, as one stream of Ray tasks (so a grid
    study keeps the cluster full to its end); returns each sweep's (columns, summary).

    Every sweep's folder is started (or resumed, or refused) before any work; the driver
    appends each finished batch to its sweep's ``samples.jsonl`` and keeps one record per
    index, then writes each table from the records."""
    import ray

    plans, todo = [], []
    for k, (args, out) in enumerate(sweeps):
        if out is None:
            raise ValueError("the Ray engine needs out=: the folder the samples are appended to")
        a = dict(args)
        plan = _native.SweepPlan(a.pop("scenario"), a.pop("samples"), **a)
        done = numpy.zeros(plan.samples, dtype=bool)
        done[plan.start(str(out))] = True  # refuses a folder of another sweep before any work
        plans.append((plan, str(out), done))
        todo.append(numpy.flatnonzero(~done))
    total = sum(p.samples for p, _, _ in plans)
    if any(len(t) for t in todo):
        started_here = _connect(address)
        try:
            cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
            left = sum(len(t) for t in todo)
            size = batch or max(1, min(64, left // (20 * cpus) or 1))
            task = ray.remote(num_cpus=cpus_per_task, max_retries=5)(_batch_task)
            pending = {}
            for k, indices in enumerate(todo):
                for j in range(0, len(indices), size):
                    chunk = indices[j : j + size]
                    pending[task.remote(dict(sweeps[k][0]), chunk.tolist(), cpus_per_task)] = (k, chunk)
            _drive(pending, plans, total, progress)
        finally:
            if started_here:
                ray.shutdown()
    return [plan.finish(out) for plan, out, _ in plans]


def _drive(pending, plans, total, progress):
    """The driver's loop: waits for batches as they finish, appends their records to their
    sweep's folder (one per index) and reports progress (samples done, rate, ETA).

    ``pending`` maps each task to (sweep number, its indices as an array); ``plans`` holds
    (plan, folder, mask of the indices done) per sweep."""
    import ray

    t0 = time.monotonic()
    done_here = 0
    done_total = sum(int(done.sum()) for _, _, done in plans)
    refs = list(pending)
    while refs:
        # Whatever has finished (up to 256 at once, or what is ready within 0.5 s): one
        # wait per round instead of one per task, so the loop stays linear in the tasks
        # when thousands are pending.
        ready, refs = ray.wait(refs, num_returns=min(len(refs), 256), timeout=0.5)
        for ref in ready:
            k, indices = pending.pop(ref)
            try:
                lines = ray.get(ref)
            except ray.exceptions.RayTaskError as e:
                cause = e.cause if hasattr(e, "cause") else e
                raise RayEngineError(f"a worker could not run samples {indices[0]}…{indices[-1]}: {cause}") from None
            plan, out, done = plans[k]
            # `done` is a mask over the sweep's indices and `indices` an index array: the
            # bookkeeping is a few numpy calls per batch, not Python work per sample.
            if not done[indices].any():
                plan.append_text(out, lines)
                fresh = len(indices)
            else:  # a batch that ran twice: keep one record per index
                kept = [line for i, line in zip(indices, lines.splitlines(keepends=True)) if not done[i]]
                plan.append(out, kept)
                fresh = len(kept)
            done[indices] = True
            done_here += fresh
            done_total += fresh
        if not ready:
            continue
        if progress is not None:
            progress(done_total, total)
        else:
            rate = done_here / max(time.monotonic() - t0, 1e-9)
            eta = (total - done_total) / rate if rate > 0 else float("inf")
            print(f"\rsweep: {done_total}/{total} samples, {rate:.1f}/s, ETA {eta:.0f} s",
                  end="", file=sys.stderr, flush=True)
    if progress is None:
        print(file=sys.stderr)


def run_on_ray(plan_args: dict, *, out, address=None, batch=None, progress=None, cpus_per_task=1):
    """One sweep on Ray (:func:`run_sweeps_on_ray` of one): (columns, summary)."""
    return run_sweeps_on_ray([(plan_args, out)], address=address, batch=batch, progress=progress,
                             cpus_per_task=cpus_per_task)[0]
