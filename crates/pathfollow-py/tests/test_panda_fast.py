"""`Panda-fast` (issue 18) against TOPP-RA: the run's own joint path (its last lap, q
against η1) under the same joint velocity (URDF) and acceleration limits, by ``toppra``
(scripts/lap_vs_toppra.py). The run cannot lap faster than the time-optimal traversal of
the joint path it took within those limits unless it broke them; the independent
recomputation of |q̇|/limit and |q̈|/limit from the time series agrees with the summary.
The ratio run / TOPP-RA is printed (the issue's target is ≤ 1.10)."""

import importlib.util
import json
import subprocess
from pathlib import Path

import pytest

from test_package import _cli

ROOT = Path(__file__).resolve().parents[3]


def _script():
    spec = importlib.util.spec_from_file_location("lap_vs_toppra", ROOT / "scripts/lap_vs_toppra.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_panda_fast_against_toppra_on_its_own_joint_path(tmp_path):
    pytest.importorskip("toppra")
    out = tmp_path / "fast"
    p = subprocess.run([_cli(), "run", "Panda-fast", "--out", str(out)], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    r = _script().compare(out)
    m = json.loads((out / "summary.json").read_text())["measures"]
    print(f"TOPP-RA lap {r['toppra_lap']:.4f} s, run {r['run_lap']:.4f} s, ratio {r['ratio']:.4f}; "
          f"|q̇|/limit {r['velocity_ratio']:.4f}, |q̈|/limit {r['acceleration_ratio']:.4f}")
    laps = r["toppra_laps"]
    # The middle of three rest-to-rest laps is the periodic optimum (the ends are slower).
    assert laps[0] > laps[1] and laps[2] > laps[1]
    assert r["run_lap"] >= r["toppra_lap"], "faster than time-optimal under the limits"
    assert r["velocity_ratio"] <= 1.0 and r["acceleration_ratio"] <= 1.0
    assert abs(r["run_lap"] - m["lap_time"]) < 2e-3
    assert abs(r["velocity_ratio"] - m["joint_rates"]["velocity"]["ratio"]) < 1e-6
    assert abs(r["acceleration_ratio"] - m["joint_rates"]["acceleration"]["ratio"]) < 1e-3
