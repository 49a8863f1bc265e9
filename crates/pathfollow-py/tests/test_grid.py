"""Grid studies (issue 16): the Cartesian product of scenarios, transversal poles and
plant ranges, each point a Monte Carlo sweep the command line reproduces byte for byte,
a success table per point and a heat map; resumed by a rerun, another grid's folder
refused."""

import csv
import subprocess
import sys

import pytest

import pathfollow
from test_package import _cli

ARGS = dict(samples=6, duration=8.5, seed=5, transversal_poles=[8, 20], mass_ranges=[(0.7, 1.3)],
            motor_ranges=[(0.8, 1.2)])


def test_a_grid_runs_every_point_as_the_command_lines_sweep(tmp_path):
    out = tmp_path / "grid"
    seen = []
    r = pathfollow.sweep.grid(["S3"], out=out, progress=lambda done, total: seen.append((done, total)), **ARGS)
    assert len(r.points) == 2 and seen[-1] == (12, 12), seen[-3:]
    rows = list(csv.DictReader((out / "grid.csv").open()))
    assert [(row["scenario"], row["transversal_pole"], row["mass_lo"], row["motor_hi"]) for row in rows] == [
        ("S3", "8", "0.7", "1.2"), ("S3", "20", "0.7", "1.2")]
    for row, point in zip(rows, r.summary["points"]):
        s = point["summary"]
        assert int(row["successes"]) == s["successes"] and float(row["success_rate"]) == s["success_rate"]
        assert float(row["rms_after_max"]) == s["measures"]["cross_track_rms_after"]["max"]
    # The slower pole leaves more error: the table is the sweeps', not a constant.
    assert float(rows[0]["rms_after_median"]) > 5 * float(rows[1]["rms_after_median"]), rows
    for ext, magic in (("png", b"\x89PNG"), ("svg", b"<svg")):
        assert (out / f"heatmap_success.{ext}").read_bytes()[:4] == magic
    # Point 1 is `pathfollow sweep S3 --transversal-pole 20 --mass-range 0.7,1.3 ...`.
    cli = tmp_path / "cli"
    p = subprocess.run([_cli(), "sweep", "S3", "--samples", "6", "--duration", "8.5", "--seed", "5",
                        "--transversal-pole", "20", "--mass-range", "0.7,1.3", "--motor-range", "0.8,1.2",
                        "--out", str(cli)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    point = out / "points" / rows[1]["folder"]
    assert rows[1]["folder"] == "001-S3-a20-m0.7_1.3-k0.8_1.2"
    for f in ("table.csv", "sweep_summary.json"):
        assert (point / f).read_bytes() == (cli / f).read_bytes(), f
    # A rerun resumes: nothing to run, the same files.
    before = (out / "grid.csv").read_bytes()
    r2 = pathfollow.sweep.grid(["S3"], out=out, **ARGS)
    assert (out / "grid.csv").read_bytes() == before and len(r2.table["point"]) == 2


def test_bad_grids_are_refused_clearly_and_overwrite_nothing(tmp_path):
    out = tmp_path / "grid"
    pathfollow.sweep.grid(["S3"], out=out, **dict(ARGS, samples=2, transversal_poles=[20]))
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(pathfollow.errors.PathfollowError, match="holds another grid study \\(1 points of 2 samples\\)"):
        pathfollow.sweep.grid(["S3"], out=out, **dict(ARGS, samples=3, transversal_poles=[20]))
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    with pytest.raises(ValueError, match="--transversal-pole 0: need a positive rate"):
        pathfollow.sweep.grid(["S3"], out=tmp_path / "b", **dict(ARGS, transversal_poles=[0]))
    with pytest.raises(ValueError, match="appears twice"):
        pathfollow.sweep.grid(["S3", "S3"], out=tmp_path / "c", **ARGS)
    # A bad point is refused before any point runs or any file is written.
    with pytest.raises(pathfollow.errors.PathfollowError, match="no transversal law"):
        pathfollow.sweep.grid(["S3", "Panda-osc"], out=tmp_path / "d", **dict(ARGS, samples=1))
    assert not (tmp_path / "d").exists()
    r = subprocess.run([sys.executable, "-m", "pathfollow.sweep", "grid", "S3", "--samples", "2",
                        "--transversal-pole", "8,x", "--out", str(tmp_path / "e")], capture_output=True, text=True)
    assert r.returncode == 2 and "'8,x': expected numbers separated by commas" in r.stderr, r.stderr
