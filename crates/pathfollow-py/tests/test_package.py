"""The Python package against the library it wraps: paths, scenarios, controllers, runs,
and bad input — every refusal a Python exception with the library's message, never a
crash of the interpreter."""

import json

import numpy as np
import pytest

pf = pytest.importorskip("pathfollow._native") and __import__("pathfollow")

PANDA_LOCKED = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
WAYPOINTS = np.array(
    [[0.5 + 0.1 * np.sin(2 * t), 0.15 * np.sin(t), 0.45 + 0.05 * np.cos(2 * t)] for t in 2 * np.pi * np.arange(14) / 14]
)


def test_a_spline_passes_through_its_waypoints_and_projects_onto_itself():
    path = pf.Path.spline(WAYPOINTS, closed=True, degree=5)
    assert path.dim == 3 and path.closed and path.length > 0
    s = path.sample(8)
    # Sample k·8 of a closed spline is waypoint k.
    np.testing.assert_allclose(s["point"][::8], WAYPOINTS, atol=1e-12)
    assert s["frame"].shape == (14 * 8, 3, 3)
    # The frame is orthonormal at every sample.
    gram = np.einsum("kij,klj->kil", s["frame"], s["frame"])
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), atol=1e-9)
    # Points on the path project onto themselves, at their arclength.
    r = path.project(s["point"][1::5])
    assert np.max(r["distance"]) < 1e-9
    np.testing.assert_allclose(r["s"], s["s"][1::5], atol=1e-7)
    # A point off the path: its distance is the distance to the nearest point returned.
    off = s["point"][3] + 0.01 * s["frame"][3][1]
    r = path.project(off[None, :])
    np.testing.assert_allclose(r["distance"][0], np.linalg.norm(off - r["nearest"][0]), rtol=1e-12)
    assert r["distance"][0] <= 0.01 + 1e-9


def test_info_matches_the_path():
    path = pf.Path.circle([0, 0, 0.5], 0.2, [1, 0, 0], [0, 1, 0])
    info = path.info(period=0.001)
    # A circle is built as the ellipse with equal axes.
    assert info["kind"] == "ellipse" and info["dimension"] == 3 and info["closed"]
    assert info["length"] == pytest.approx(2 * np.pi * 0.2, rel=1e-12)
    assert info["curvature_min"] == pytest.approx(5.0, rel=1e-9)
    assert info["safe_speed"] > 0


def test_a_path_file_and_its_errors(tmp_path):
    good = tmp_path / "p.toml"
    good.write_text('[path]\nkind = "line"\nstart = [0, 0]\nend = [1, 0]\n')
    assert pf.Path.load(good).length == pytest.approx(1.0)
    bad = tmp_path / "bad.toml"
    bad.write_text('[path]\nkind = "line"\nstart = [0, 0]\nend = [1, "x"]\n')
    with pytest.raises(pf.SpecError) as e:
        pf.Path.load(bad)
    assert "bad.toml:4:" in str(e.value) and "end" in str(e.value)
    with pytest.raises(FileNotFoundError, match="no such file"):
        pf.Path.load(tmp_path / "missing.toml")
    with pytest.raises(pf.PathError, match="waypoints"):
        pf.Path.spline([[0, 0, 0]])
    with pytest.raises(ValueError, match=r"not finite"):
        pf.Path.spline([[0, 0, 0], [1, np.nan, 0], [2, 0, 0]])
    with pytest.raises(ValueError, match=r"expected \(n, 3\)"):
        pf.Path.spline(WAYPOINTS, closed=True).project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="frame"):
        pf.Path.line([0, 0, 0], [1, 0, 0], frame="sideways")


def test_scenarios_load_and_refuse_clearly(tmp_path):
    assert "Panda" in pf.builtins()
    s = pf.Scenario("Panda")
    assert s.name == "Panda" and s.period == 0.001 and s.duration > s.settle_time
    assert s.initial_q.shape == (7,) and s.joint_names[0] == "panda_joint1"
    assert s.urdf_text == pf.robot_urdf("panda") and s.locked == PANDA_LOCKED
    with pytest.raises(pf.SpecError, match="unknown scenario `Pandas`"):
        pf.Scenario("Pandas")
    with pytest.raises(FileNotFoundError):
        pf.Scenario(str(tmp_path / "none.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text(pf.Scenario("S3").source and '[scenario]\nname = "x"\ndescripton = "typo"\n')
    with pytest.raises(pf.SpecError, match="bad.toml"):
        pf.Scenario(str(bad))
    with pytest.raises(ValueError, match="settle_time"):
        s.with_duration(1.0)


def test_a_controller_in_the_users_loop_and_its_bad_input():
    path = pf.Path.spline(WAYPOINTS, closed=True, degree=5)
    c = pf.Controller.for_urdf("panda", path, tip_link="panda_hand_tcp", locked=PANDA_LOCKED)
    assert (c.dof, c.inputs, c.kind) == (7, 7, "torque")
    q = pf.Scenario("Panda").initial_q
    qd = np.zeros(7)
    u = c.step(0.0, q, qd)
    assert u.shape == (7,) and np.all(np.isfinite(u))
    assert c.status in ("approaching", "saturated", "on path")
    out = np.empty(7)
    assert c.step(0.001, q, qd, out) is out
    report = c.report()
    assert report.shape == (len(c.channels),) and c.channels[:2] == ["eta1", "eta2"]
    with pytest.raises(ValueError, match="q has 3 entries, expected 7"):
        c.step(0.002, q[:3], qd)
    with pytest.raises(ValueError, match=r"qd\[2\] = NaN is not finite"):
        c.step(0.002, q, np.array([0, 0, np.nan, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="time does not increase"):
        c.step(0.0005, q, qd)
    with pytest.raises(ValueError, match="out has 3 entries"):
        c.step(0.003, q, qd, np.empty(3))
    with pytest.raises(ValueError, match="no joint `elbow`"):
        pf.Controller.for_urdf("panda", path, tip_link="panda_hand_tcp", locked=PANDA_LOCKED, preferred_ranges={"elbow": (0, 1)})
    with pytest.raises(pf.UrdfError, match="nowhere"):
        pf.Controller.for_urdf("panda", path, tip_link="nowhere", locked=PANDA_LOCKED)
    with pytest.raises(pf.PathError, match="R\\^2"):
        pf.Controller.for_urdf("panda", pf.Path.line([0, 0], [1, 0]), tip_link="panda_hand_tcp", locked=PANDA_LOCKED)


def test_the_velocity_controller_of_a_scenario():
    c = pf.Controller("UR5-velocity")
    assert c.kind == "kinematic" and c.inputs == 6
    s = pf.Scenario("UR5-velocity")
    u = c.step(0.0, s.initial_q, s.initial_qd)
    assert u.shape == (6,) and np.all(np.isfinite(u))


def test_run_returns_the_time_series_and_writes_the_folder(tmp_path):
    s = pf.Scenario("Panda").with_duration(3.5)
    r = pf.run(s, out=tmp_path / "run", dataframe=False)
    ts = r.timeseries
    assert len(ts["t"]) == 3500 and r.summary["control_steps"] == 3500
    header = (tmp_path / "run" / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header == list(ts.keys())
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk["measures"] == r.summary["measures"] and on_disk["scenario"] == "Panda"
    assert r.summary["measures"]["cross_track"]["rms_after"] < 1e-4


def test_measure_log_refuses_a_log_that_does_not_fit():
    s = pf.Scenario("Panda")
    n = 5
    args = dict(t=np.arange(n) * 1e-3, q=np.zeros((n, 7)), qd=np.zeros((n, 7)), y=np.zeros((n, 3)),
                u_cmd=np.zeros((n, 7)), u=np.zeros((n, 7)), channels=np.zeros((n, 0)), channel_names=[])
    with pytest.raises(ValueError, match="q has 4 rows"):
        pf.measure_log(s, **{**args, "q": np.zeros((4, 7))})
    with pytest.raises(pf.SpecError, match="joints"):
        pf.measure_log(s, **{**args, "q": np.zeros((n, 6)), "qd": np.zeros((n, 6))})
    with pytest.raises(pf.SpecError, match="does not increase"):
        pf.measure_log(s, **{**args, "t": np.zeros(n)})


def test_arguments_of_the_wrong_kind_raise_value_errors_that_say_what_was_given():
    arm = pf.Arm("ur5", tip_link="ee_link")
    with pytest.raises(ValueError, match=r"q: expected a 1-D array of numbers, got an array of shape \(2, 3\)"):
        arm.mass_matrix(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="q: expected a 1-D array of numbers, got a NoneType"):
        arm.jacobian(None)
    with pytest.raises(ValueError, match="waypoints: expected a 2-D array"):
        pf.Path.spline([0.0, 1.0, 2.0])
    with pytest.raises(pf.ModelError, match="not finite"):
        arm.bias(np.zeros(6), np.full(6, 1e300))
    with pytest.raises(FileNotFoundError, match="not a shipped robot"):
        pf.Arm("pandaa")
    with pytest.raises(ValueError, match="magnitude"):
        pf.Arm("ur5", gravity=-9.81)
    c = pf.Controller("UR5")
    with pytest.raises(ValueError, match="qd: expected a 1-D array"):
        c.step(0.0, np.zeros(6), "fast")


def test_replay_in_rust_gives_the_commands_of_step_one_by_one():
    ts = pf.run(pf.Scenario("Panda").with_duration(3.2), dataframe=False).timeseries
    q = np.column_stack([ts[f"q{i}"] for i in range(7)])[:500]
    qd = np.column_stack([ts[f"qd{i}"] for i in range(7)])[:500]
    t = ts["t"][:500]
    u, seconds = pf.Controller("Panda").replay(t, q, qd)
    c = pf.Controller("Panda")
    one_by_one = np.array([c.step(t[k], q[k], qd[k]) for k in range(len(t))])
    assert np.array_equal(u, one_by_one)
    assert seconds.shape == (500,) and np.all(seconds > 0)
    with pytest.raises(ValueError, match="must agree"):
        pf.Controller("Panda").replay(t[:3], q[:4], qd[:4])


def test_the_controller_from_python_computes_what_the_librarys_simulation_computed():
    # Panda's sensors are exact: the controller saw the logged states, so the embedded
    # controller replayed on them must give the logged commands, to the bit.
    ts = pf.run(pf.Scenario("Panda").with_duration(3.5), dataframe=False).timeseries
    q = np.column_stack([ts[f"q{i}"] for i in range(7)])
    qd = np.column_stack([ts[f"qd{i}"] for i in range(7)])
    u, _ = pf.Controller("Panda").replay(ts["t"], q, qd)
    assert np.array_equal(u, np.column_stack([ts[f"u_cmd{i}"] for i in range(7)]))


def test_the_cpm_scenarios_have_controllers_too():
    c = pf.Controller("S3")
    s = pf.Scenario("S3")
    assert (c.kind, c.dof) == ("torque", len(s.joint_names))
    u = c.step(0.0, s.initial_q, s.initial_qd)
    assert np.all(np.isfinite(u)) and c.status in ("approaching", "on path")
    assert c.cross_track > 0
    with pytest.raises(ValueError, match="time does not increase"):
        c.step(0.0, s.initial_q, s.initial_qd)


def _cli():
    """The `pathfollow` binary of this checkout, if built."""
    import os
    from pathlib import Path as P

    root = P(__file__).resolve().parents[3]
    for candidate in (os.environ.get("PATHFOLLOW_CLI"), root / "target/release/pathfollow", root / "target/debug/pathfollow"):
        if candidate and P(candidate).is_file():
            return str(candidate)
    if os.environ.get("PATHFOLLOW_REQUIRE_CLI"):
        pytest.fail("PATHFOLLOW_REQUIRE_CLI is set but no pathfollow binary is built")
    pytest.skip("no pathfollow binary built (cargo build -p pathfollow-cli)")


def test_a_sweep_from_python_writes_the_files_of_the_command_line_byte_for_byte(tmp_path):
    import subprocess

    args = ["S3", "--samples", "4", "--seed", "7", "--duration", "8.5", "--mass-range", "0.7,1.3", "--motor-range", "0.8,1.2"]
    cli = subprocess.run([_cli(), "sweep", *args, "--out", str(tmp_path / "cli")], capture_output=True, text=True, timeout=900)
    assert cli.returncode == 0, cli.stderr
    seen = []
    r = pf.sweep("S3", 4, seed=7, duration=8.5, mass_range=(0.7, 1.3), motor_range=(0.8, 1.2),
                 out=tmp_path / "py", progress=lambda done, total: seen.append((done, total)), dataframe=False)
    for f in ("table.csv", "sweep_summary.json"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert r.summary["sweep"]["samples"] == 4 and len(r.table["index"]) == 4
    assert seen and seen[-1][1] == 4
    # Without a folder: the same records, no file.
    again = pf.sweep("S3", 4, seed=7, duration=8.5, mass_range=(0.7, 1.3), motor_range=(0.8, 1.2), dataframe=False)
    assert again.summary == r.summary
    with pytest.raises(ValueError, match="samples"):
        pf.sweep("S3", 0)
    with pytest.raises(pf.SpecError):
        pf.sweep("S4", 2)
