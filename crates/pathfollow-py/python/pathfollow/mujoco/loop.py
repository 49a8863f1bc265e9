"""The controller against MuJoCo's dynamics: a scenario's torque-driven arm loaded into
MuJoCo (:func:`pathfollow.mujoco.model.build_model`, the same URDF), the scenario's
controller (:class:`pathfollow.Controller`) closing the loop at the scenario's control
period, and the run measured and written by the library (:func:`pathfollow.measure_log`)
in the format of ``pathfollow run``: ``timeseries.csv``, ``path.csv``, the report and
``summary.json``.

What is measured is what MuJoCo did: ``y`` is MuJoCo's tool site position after each
step's state, its distance to the path is the library's global projection, and ``u`` is
MuJoCo's actuator force; the controller's own ξ only appears as its channels.

The plant is MuJoCo's: its rigid-body dynamics, its integrator (MuJoCo's default,
semi-implicit Euler, unless another is asked for: RK4 is 3× the cost per step) and,
when asked, joint effects the controller's model lacks (``armature``, ``damping``,
``frictionloss``). A push on the tool (the scenario's ``[simulation.push]`` or ``push``)
goes through ``data.xfrc_applied`` on the tool's body: the force, and the moment that
puts it at the tool point.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path as FilePath

import mujoco
import numpy as np

from .. import Controller, Scenario, SingularConfiguration, measure_log
from .model import ArmPlantModel, build_model


@dataclass
class MujocoRun:
    """What :func:`run_mujoco` returns."""

    #: The summary as ``summary.json`` holds it (dict).
    summary: dict
    #: The time series: t, q, qd, y (MuJoCo's tool site), u_cmd, u (MuJoCo's actuator
    #: force), channels (the controller's), step_times (s).
    arrays: dict = field(repr=False)
    #: The MuJoCo model used.
    plant: ArmPlantModel = field(repr=False)
    #: Wall-clock time of the loop (s) and simulated time (s).
    wall_time: float = 0.0
    sim_time: float = 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def _scenario(scenario) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    return Scenario(str(scenario))


def run_mujoco(
    scenario,
    *,
    out=None,
    duration: float | None = None,
    armature=0.0,
    damping=0.0,
    frictionloss=0.0,
    push=None,
    integrator: str = "Euler",
    substeps: int = 1,
) -> MujocoRun:
    """Runs ``scenario`` (a :class:`pathfollow.Scenario`, a built-in name or a file) with
    MuJoCo as the plant.

    Args:
        out: a folder to write as ``pathfollow run --out`` does (None: nothing written).
        duration: overrides ``simulation.duration`` (s).
        armature, damping, frictionloss: MuJoCo-side joint effects the controller's model
            lacks (kg·m², N·m·s/rad, N·m; scalars or one per joint).
        push: ``(force, start, duration)`` on the tool (N, world frame; s), replacing the
            scenario's ``[simulation.push]``; it is measured as ``pathfollow compare
            --push`` measures it.
        integrator: MuJoCo's integrator: "Euler" (MuJoCo's default, semi-implicit), "RK4",
            "implicitfast", "implicit".
        substeps: MuJoCo steps per control period (the torque is held over them).
    """
    sc = _scenario(scenario)
    if duration is not None:
        sc = sc.with_duration(duration)
    if push is not None:
        force, start, length = push
        sc = sc.with_push(list(map(float, force)), float(start), float(length))
    if substeps < 1:
        raise ValueError(f"substeps = {substeps}: give at least 1")
    period = sc.period
    controller = Controller(sc)
    if controller.kind == "kinematic":
        raise ValueError(
            f"{sc.name}: MuJoCo runs torque-driven arms; this scenario's controller is {controller.kind}"
        )
    plant = build_model(
        sc.urdf_text,
        tip_link=sc.tip_link,
        tip_offset=sc.tip_offset,
        locked=sc.locked,
        armature=armature,
        damping=damping,
        frictionloss=frictionloss,
        gravity=(0.0, 0.0, -sc.gravity),
        timestep=period / substeps,
        integrator=integrator,
    )
    if tuple(plant.joint_names) != tuple(controller.joint_names):
        raise ValueError(
            f"MuJoCo's joints {plant.joint_names} are not the controller's {controller.joint_names}"
        )
    m = plant.model
    d = mujoco.MjData(m)
    qa, va, act = _slice(plant.qpos_adr), _slice(plant.dof_adr), _slice(plant.actuator_ids)
    d.qpos[qa] = sc.initial_q
    d.qvel[va] = sc.initial_qd
    mujoco.mj_forward(m, d)

    steps = int(round(sc.duration / period))
    n, nu, nc = controller.dof, controller.inputs, len(controller.channels)
    t_log = np.empty(steps)
    q_log = np.empty((steps, n))
    qd_log = np.empty((steps, n))
    y_log = np.empty((steps, 3))
    cmd_log = np.empty((steps, nu))
    u_log = np.empty((steps, nu))
    ch_log = np.empty((steps, nc))
    step_times = np.empty(steps)
    u = np.zeros(nu)
    site, body = plant.tool_site_id, plant.tip_body_id
    window = sc.push
    if window is not None:
        force = np.asarray(window[0], dtype=float)
        p_start, p_end = window[1], window[1] + window[2]

    # What the controller measures and the log records must be the state at t_k with its
    # kinematics: with MuJoCo's Euler-family integrators mj_step leaves the positions
    # of the state before the step in site_xpos, so each step is split — mj_step1 (the
    # position and velocity stages at t_k), the control, mj_step2 (the integration). RK4
    # cannot be split; its step ends with the kinematics of the new state.
    split = integrator != "RK4"
    if split and substeps != 1:
        raise ValueError("substeps > 1 needs integrator = \"RK4\" (the split step integrates once)")
    controller.initialize(d.qpos[qa], d.qvel[va])
    clock = time.perf_counter
    wall0 = clock()
    for k in range(steps):
        t = k * period
        if split:
            mujoco.mj_step1(m, d)
        q = d.qpos[qa]
        qd = d.qvel[va]
        t0 = clock()
        try:
            controller.step(t, q, qd, u)
        except SingularConfiguration as e:
            u[:] = e.command
        step_times[k] = clock() - t0
        t_log[k] = t
        q_log[k] = q
        qd_log[k] = qd
        y_log[k] = d.site_xpos[site]
        cmd_log[k] = u
        controller.report(ch_log[k])
        d.ctrl[act] = u
        if window is not None:
            if p_start <= t < p_end:
                # The force at the tool point: the force at the body's centre of mass plus
                # the moment (p_tool − p_com) × F.
                d.xfrc_applied[body, :3] = force
                d.xfrc_applied[body, 3:] = np.cross(d.site_xpos[site] - d.xipos[body], force)
            else:
                d.xfrc_applied[body] = 0.0
        if split:
            mujoco.mj_step2(m, d)
        else:
            for _ in range(substeps):
                mujoco.mj_step(m, d)
        u_log[k] = d.actuator_force[act]
    wall = clock() - wall0

    arrays = {
        "t": t_log,
        "q": q_log,
        "qd": qd_log,
        "y": y_log,
        "u_cmd": cmd_log,
        "u": u_log,
        "channels": ch_log,
        "step_times": step_times,
    }
    effects = {
        "armature": armature,
        "damping": damping,
        "frictionloss": frictionloss,
    }
    summary = measure_log(
        sc,
        t=t_log,
        q=q_log,
        qd=qd_log,
        y=y_log,
        u_cmd=cmd_log,
        u=u_log,
        channels=ch_log,
        channel_names=controller.channels,
        step_times=step_times,
        plant={
            "simulator": f"MuJoCo {mujoco.__version__}",
            "integrator": integrator,
            "timestep": period / substeps,
            "effects": {k: _plain(v) for k, v in effects.items()},
            "wall_time": wall,
            "real_time_factor": sc.duration / wall if wall > 0 else None,
        },
        out=None if out is None else str(FilePath(out)),
    )
    return MujocoRun(summary=summary, arrays=arrays, plant=plant, wall_time=wall, sim_time=steps * period)


def _slice(index: np.ndarray):
    """A contiguous run of indices as a slice (numpy then gives views, not copies), else
    the index array itself."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def _plain(v):
    """A JSON-able copy of a scalar or a sequence."""
    if np.isscalar(v):
        return float(v)
    return [float(x) for x in v]
