"""The sweep on a Ray cluster (issue 16): a local Ray head on 127.0.0.1 with two CPUs, in a
network namespace of the test's own (`unshare -n`, loopback only), 64 samples of S3, one
worker process killed mid-run; the table must be the command line's, byte for byte. The
cluster is stopped at the end, also on failure (a trap in the namespace's shell)."""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from test_package import _cli

ray = pytest.importorskip("ray")
pytest.importorskip("pathfollow._native")

ARGS = ["S3", "--samples", "64", "--seed", "3", "--duration", "8.5", "--mass-range", "0.7,1.3", "--motor-range", "0.8,1.2"]


def _namespace_works():
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    return r.returncode == 0


def _require():
    if not _namespace_works():
        if os.environ.get("PATHFOLLOW_REQUIRE_RAY"):
            pytest.fail("PATHFOLLOW_REQUIRE_RAY is set but `unshare -n` does not work here")
        pytest.skip("no network namespace (unshare -n) here")


def _in_namespace(script: str, timeout=600):
    """Runs a bash script in a fresh network namespace (loopback only)."""
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}", RAY_USAGE_STATS_ENABLED="0")
    return subprocess.run(["unshare", "-n", "bash", "-c", textwrap.dedent(script)], capture_output=True, text=True,
                          timeout=timeout, env=env)


# A Ray head on 127.0.0.1 with two CPUs, started in the namespace and stopped on exit
# (also on failure). Ray's sockets live under its temp dir: a short path (a Unix
# socket's is at most 107 bytes), removed with the cluster.
HEAD = """
set -u
ip link set lo up
export RAY_TMPDIR=$(mktemp -d /tmp/pfray.XXXXXX)
trap 'ray stop --force >/dev/null 2>&1; sleep 1; rm -rf "$RAY_TMPDIR"' EXIT
ray get-auth-token --generate >/dev/null 2>&1 || true
ray start --head --node-ip-address 127.0.0.1 --port 6399 --num-cpus 2 --include-dashboard false \\
    --disable-usage-stats --temp-dir $RAY_TMPDIR >/dev/null 2>&1 || { echo "ray start failed"; exit 3; }
"""


def _with_head(script: str, timeout=600):
    """Runs a bash script in a fresh network namespace after starting :data:`HEAD` there."""
    return _in_namespace(HEAD + textwrap.dedent(script), timeout=timeout)


def test_a_ray_sweep_survives_a_killed_worker_and_writes_the_cli_table(tmp_path):
    _require()
    cli = subprocess.run([_cli(), "sweep", *ARGS, "--out", str(tmp_path / "cli")], capture_output=True, text=True, timeout=900)
    assert cli.returncode == 0, cli.stderr
    out = tmp_path / "ray"
    r = _with_head(f"""
        python -m pathfollow.sweep {' '.join(ARGS)} --engine ray --address 127.0.0.1:6399 --batch 4 --out {out} &
        driver=$!
        # Kill one worker process once the first samples are in.
        for i in $(seq 1 600); do
            [ -f {out}/samples.jsonl ] && [ $(wc -l < {out}/samples.jsonl) -ge 8 ] && break
            sleep 0.1
        done
        victim=$(pgrep -f '^ray::_batch_task' | head -1)
        echo "killing worker $victim after $(wc -l < {out}/samples.jsonl) samples"
        [ -n "$victim" ] && kill -9 $victim
        wait $driver
        status=$?
        echo "driver exit $status"
        exit $status
    """)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stdout}{r.stderr[-3000:]}"
    assert "killing worker " in r.stdout and "killing worker  after" not in r.stdout, r.stdout
    for f in ("table.csv", "sweep_summary.json"):
        assert (out / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    lines = (out / "samples.jsonl").read_text().splitlines()
    assert len(lines) == 64


def test_ray_sweep_bad_input_is_clear_and_overwrites_nothing(tmp_path):
    _require()
    # An unreachable address (nothing listens on this loopback port).
    r = subprocess.run([sys.executable, "-m", "pathfollow.sweep", "S3", "--samples", "4", "--mass-range", "0.9,1.1",
                        "--engine", "ray", "--address", "127.0.0.1:9", "--out", str(tmp_path / "a")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "cannot reach the Ray cluster at 127.0.0.1:9" in r.stderr, r.stderr
    # A folder written by another sweep: refused before any work, its files untouched.
    other = tmp_path / "other"
    local = subprocess.run([sys.executable, "-m", "pathfollow.sweep", "S3", "--samples", "2", "--duration", "8.5",
                            "--mass-range", "0.9,1.1", "--out", str(other)], capture_output=True, text=True, timeout=600)
    assert local.returncode == 0, local.stderr
    before = {p.name: p.read_bytes() for p in other.iterdir()}
    r = subprocess.run([sys.executable, "-m", "pathfollow.sweep", "S3", "--samples", "3", "--duration", "8.5",
                        "--mass-range", "0.9,1.1", "--engine", "ray", "--out", str(other)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "another sweep" in r.stderr, r.stderr
    assert {p.name: p.read_bytes() for p in other.iterdir()} == before
    # A scenario file nobody can read.
    r = subprocess.run([sys.executable, "-m", "pathfollow.sweep", str(tmp_path / "none.toml"), "--samples", "2",
                        "--engine", "ray", "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "no such file" in r.stderr, r.stderr


GRID = ["grid", "S3", "--samples", "4", "--seed", "3", "--duration", "8.5", "--transversal-pole", "8,20",
        "--mass-range", "0.7,1.3", "--mass-range", "0.5,1.5"]


def test_a_grid_on_ray_writes_the_local_engines_files(tmp_path):
    _require()
    local = subprocess.run([sys.executable, "-m", "pathfollow.sweep", *GRID, "--out", str(tmp_path / "local")],
                           capture_output=True, text=True, timeout=900)
    assert local.returncode == 0, local.stderr
    out = tmp_path / "ray"
    r = _with_head(f"""
        python -m pathfollow.sweep {' '.join(GRID)} --engine ray --address 127.0.0.1:6399 --batch 3 --out {out}
    """)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stdout}{r.stderr[-3000:]}"
    assert "000-S3-a8-m0.7_1.3: " in r.stdout, r.stdout
    files = sorted(p.relative_to(tmp_path / "local") for p in (tmp_path / "local").rglob("*") if p.is_file())
    assert len(files) >= 3 + 4 * 4, files
    for f in files:
        mine, theirs = (out / f).read_bytes(), (tmp_path / "local" / f).read_bytes()
        if f.name == "samples.jsonl":  # in the order the samples finished
            mine, theirs = sorted(mine.splitlines()), sorted(theirs.splitlines())
        assert mine == theirs, f


def test_a_ray_sweep_resumes_after_its_driver_is_killed(tmp_path):
    _require()
    cli = subprocess.run([_cli(), "sweep", *ARGS, "--out", str(tmp_path / "cli")], capture_output=True, text=True, timeout=900)
    assert cli.returncode == 0, cli.stderr
    out = tmp_path / "ray"
    r = _with_head(f"""
        python -m pathfollow.sweep {' '.join(ARGS)} --engine ray --address 127.0.0.1:6399 --batch 4 --out {out} &
        driver=$!
        for i in $(seq 1 600); do
            [ -f {out}/samples.jsonl ] && [ $(wc -l < {out}/samples.jsonl) -ge 8 ] && break
            sleep 0.1
        done
        kill -9 $driver; wait $driver 2>/dev/null
        echo "driver killed after $(wc -l < {out}/samples.jsonl) samples"
        [ -f {out}/table.csv ] && echo "a table after the kill"
        python -m pathfollow.sweep {' '.join(ARGS)} --engine ray --address 127.0.0.1:6399 --batch 4 --out {out}
    """)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stdout}{r.stderr[-3000:]}"
    assert "driver killed after " in r.stdout and "a table after the kill" not in r.stdout, r.stdout
    killed_after = int(r.stdout.split("driver killed after ")[1].split()[0])
    assert 8 <= killed_after < 64, r.stdout
    for f in ("table.csv", "sweep_summary.json"):
        assert (out / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    indices = [line.split(",")[0] for line in (out / "samples.jsonl").read_text().splitlines()]
    assert len(indices) == len(set(indices)) == 64, "each sample once: the rerun ran only the missing ones"
