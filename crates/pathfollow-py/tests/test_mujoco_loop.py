"""The controller against MuJoCo's dynamics (issue 15): the torque-driven Panda and UR5
built-ins with MuJoCo as the plant, measured from MuJoCo's own tool site by the library's
global projection; with joint effects the controller's model lacks; pushed, against the
operational-space tracker; and the command line that writes the run's folder."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("pathfollow._native")

import pathfollow as pf  # noqa: E402
from pathfollow.mujoco import run_mujoco  # noqa: E402

#: What the MuJoCo plant has and the controller's model lacks.
EFFECTS = dict(armature=0.1, damping=0.5, frictionloss=0.2)


def steady(summary):
    ct = summary["measures"]["cross_track"]
    return ct["rms_after"], ct["max_after"]


@pytest.mark.parametrize("name", ["Panda", "UR5"])
def test_on_mujoco_the_tool_stays_on_the_path(name):
    nominal = run_mujoco(name)
    rms, peak = steady(nominal.summary)
    print(f"{name} on MuJoCo, nominal: steady RMS {rms * 1e3:.3g} mm (max {peak * 1e3:.3g} mm)")
    assert rms <= 0.05e-3
    assert nominal.summary["measures"]["joint_limit_violations"] == 0
    assert nominal.summary["plant"]["simulator"].startswith("MuJoCo 4.")
    # y is MuJoCo's tool site, not the controller's belief: it agrees with the library's
    # forward kinematics of MuJoCo's q (same URDF) to rounding.
    sc = pf.Scenario(name)
    arm = pf.Arm(sc.urdf_text, tip_link=sc.tip_link, tip_offset=sc.tip_offset, locked=sc.locked)
    for k in (0, 5000, 11999):
        np.testing.assert_allclose(nominal.arrays["y"][k], arm.tool_position(nominal.arrays["q"][k]), atol=1e-12)

    # MuJoCo's RK4 instead of its default semi-implicit Euler: the same bound.
    rk4 = steady(run_mujoco(name, integrator="RK4").summary)[0]
    print(f"{name} on MuJoCo's RK4, nominal: steady RMS {rk4 * 1e3:.3g} mm")
    assert rk4 <= 0.05e-3

    effects = run_mujoco(name, **EFFECTS)
    rms, peak = steady(effects.summary)
    print(f"{name} on MuJoCo with {EFFECTS}: steady RMS {rms * 1e3:.3g} mm (max {peak * 1e3:.3g} mm)")
    assert rms <= 0.5e-3
    assert effects.summary["measures"]["joint_limit_violations"] == 0
    assert effects.summary["plant"]["effects"] == {k: float(v) for k, v in EFFECTS.items()}


def test_pushed_on_mujoco_the_path_follower_returns_to_the_path_and_the_tracker_does_not_keep_up():
    push = ([0.0, 11.2, 16.6], 3.6, 0.2)  # as `pathfollow compare Panda Panda-osc --push`
    follower = run_mujoco("Panda", push=push, **EFFECTS).summary["extras"]["push"]["path"]
    tracker = run_mujoco("Panda-osc", push=push, **EFFECTS).summary["extras"]["push"]["path"]
    print(f"pushed on MuJoCo: path follower {follower['max'] * 1e3:.3g} mm, back in {follower['recovery_time']} s; "
          f"tracker {tracker['max'] * 1e3:.3g} mm, back in {tracker['recovery_time']} s")
    assert follower["recovery_time"] is not None and follower["recovery_time"] < 1.0
    assert follower["max"] < 0.5 * tracker["max"]


def test_the_command_line_writes_the_folder_of_pathfollow_run(tmp_path):
    out = tmp_path / "panda"
    r = subprocess.run(
        [sys.executable, "-m", "pathfollow.mujoco", "Panda", "--out", str(out), "--duration", "3.5"],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "cross-track RMS" in r.stdout
    for f in ("timeseries.csv", "path.csv", "report.html", "summary.json"):
        assert (out / f).is_file(), f
    with open(out / "timeseries.csv") as f:
        header = next(csv.reader(f))
        rows = sum(1 for _ in f)
    library = pf.run(pf.Scenario("Panda").with_duration(3.5), dataframe=False).timeseries
    assert header == list(library.keys())
    assert rows == 3500
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "Panda" and summary["control_steps"] == 3500
    assert set(summary["measures"]) == set(pf.run(pf.Scenario("Panda").with_duration(3.5)).summary["measures"])


@pytest.mark.parametrize(
    "args, message",
    [
        (["UR5-velocity"], "torque-driven"),
        (["Panda", "--push", "1,2"], "expected 5 numbers"),
        (["NoSuchRobot"], "unknown scenario"),
        (["Panda", "--armature", "-1"], "armature"),
    ],
)
def test_the_command_line_refuses_bad_input_clearly(tmp_path, args, message):
    r = subprocess.run(
        [sys.executable, "-m", "pathfollow.mujoco", *args, "--out", str(tmp_path / "x")],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode != 0
    assert message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x" / "summary.json").exists()
