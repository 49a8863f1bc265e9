"""Witness that Pinocchio, MuJoCo and pathfollow agree on the URDF's rigid-body dynamics.

Two legs: the MuJoCo plant (pathfollow.mujoco.model) against Pinocchio, and pathfollow's own
model (``pathfollow.Arm``: ``mass_matrix``, ``bias``, ``gravity_torques``, ``tool_position``,
``jacobian``, ``jdot_qdot``) against both, for the Panda (fingers locked at 0.02), the UR5
(also with two hinges locked off zero) and the Kinova. In the three-way tests all three
models come from the URDF text the library embeds (``pathfollow.robot_urdf``), checked equal
to the file in robots/. The pathfollow leg is skipped if the native extension is not built.

Pinocchio is the reference, built as scripts/pinocchio_reference.py builds it (locked joints
removed with buildReducedModel, the tool point a frame on the tip link's parent joint). At
random configurations (q uniform inside the joint limits clipped to ±π, v ~ N(0, 1), fixed
seed) MuJoCo and Pinocchio must agree to 1e-9 relative (max |mujoco − pinocchio| / max
|pinocchio| over the entries of each quantity) on

  M(q)                mj_fullM after mj_forward        crba (upper triangle symmetrized)
  C(q, v) v + G(q)    qfrc_bias                        rnea(q, v, 0)
  G(q)                qfrc_bias at v = 0               computeGeneralizedGravity
  tool point          site_xpos                        oMf[frame].translation
  its Jacobian        mj_jacSite (translation rows)    getFrameJacobian(LOCAL_WORLD_ALIGNED)[:3]
  J̇ q̇                 mj_jacDot(site point) @ qvel     getFrameClassicalAcceleration(
                                                          LOCAL_WORLD_ALIGNED).linear at q̈ = 0

and one step of the plant from rest must integrate Pinocchio's forward dynamics. pathfollow
must match both to the same 1e-9, and bad input to ``Arm`` must raise clear Python exceptions.

model.py is loaded by file path so that the MuJoCo–Pinocchio leg needs neither the native
extension nor the package's __init__.
"""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pin = pytest.importorskip("pinocchio")

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[2]
MODEL_PY = HERE.parent / "python" / "pathfollow" / "mujoco" / "model.py"

SEED = 20261213
SAMPLES = 12
TOLERANCE = 1e-9
OFFSETS = [(0.0, 0.0, 0.0), (0.01, -0.02, 0.03)]

ROBOTS = {
    "panda": {
        "urdf": "robots/panda.urdf",
        "locked": {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
        "tip_link": "panda_hand_tcp",
    },
    "ur5": {"urdf": "robots/ur5.urdf", "locked": {}, "tip_link": "ee_link"},
    # Three continuous joints: unlimited in MuJoCo, (cos, sin) pairs in Pinocchio.
    "kinova": {"urdf": "robots/kinova.urdf", "locked": {}, "tip_link": "j2s6s200_end_effector"},
}


def _load_plant_module():
    spec = importlib.util.spec_from_file_location("pathfollow_mujoco_model", MODEL_PY)
    module = importlib.util.module_from_spec(spec)
    # dataclasses looks the defining module up in sys.modules.
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


plant = _load_plant_module()


def urdf_text(robot):
    return (ROOT / ROBOTS[robot]["urdf"]).read_text()


def build_plant(robot, **kwargs):
    spec = ROBOTS[robot]
    kwargs.setdefault("locked", spec["locked"])
    kwargs.setdefault("tip_link", spec["tip_link"])
    return plant.build_model(urdf_text(robot), **kwargs)


def build_pinocchio(robot, tip_offset, locked=None):
    """The reduced Pinocchio model and its tool-point frame, as pinocchio_reference.py does."""
    spec = ROBOTS[robot]
    locked = spec["locked"] if locked is None else locked
    model = pin.buildModelFromUrdf(str(ROOT / spec["urdf"]))
    if locked:
        q_ref = pin.neutral(model)
        ids = []
        for name, value in locked.items():
            jid = model.getJointId(name)
            assert jid < model.njoints, name
            q_ref[model.joints[jid].idx_q] = value
            ids.append(jid)
        model = pin.buildReducedModel(model, ids, q_ref)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    fid = model.getFrameId(spec["tip_link"])
    assert fid < model.nframes
    link = model.frames[fid]
    placement = link.placement * pin.SE3(np.eye(3), np.array(tip_offset))
    point = model.addFrame(
        pin.Frame("output_point", link.parentJoint, fid, placement, pin.FrameType.OP_FRAME)
    )
    return model, point


def pinocchio_q(model, angles):
    """Pinocchio's configuration for joint angles: a continuous joint is (cos θ, sin θ)."""
    q = []
    for joint, angle in zip(model.joints[1:], angles):
        q.extend([np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle])
    return np.array(q)


def relative(mj, ref):
    return np.max(np.abs(np.asarray(mj) - ref)) / np.max(np.abs(ref))


def position_error(q, q0, step):
    """``relative(q − q0, step)``, less the rounding of q, which can exceed 1e-9 of a step.

    A step of ~4e-8 rad on q ≈ 2 rad is resolved to half an ulp of q, 2.2e-16 rad: ~6e-9
    of the step. That much (two ulps, to be safe) is not counted as an error.
    """
    rounding = 2.0 * np.spacing(np.max(np.abs(q0)))
    error = max(np.max(np.abs(q - (q0 + step))) - rounding, 0.0)
    return error / np.max(np.abs(step))


QUANTITIES = ("mass", "bias", "gravity", "point", "jacobian", "jdqd")


def random_states(lower, upper, samples=SAMPLES):
    """(angles, v) pairs: angles uniform inside the limits clipped to ±π, v ~ N(0, 1)."""
    rng = np.random.default_rng(SEED)
    lo = np.maximum(lower, -np.pi)
    hi = np.minimum(upper, np.pi)
    for _ in range(samples):
        angles = lo + (hi - lo) * rng.random(len(lo))
        v = rng.standard_normal(len(lo))
        yield angles, v


def mujoco_quantities(arm, data, angles, v):
    """MuJoCo's quantities at (angles, v), in the order of ``arm.joint_names``."""
    model = arm.model
    dofs = np.ix_(arm.dof_adr, arm.dof_adr)
    data.qpos[arm.qpos_adr] = angles
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    gravity = data.qfrc_bias[arm.dof_adr].copy()
    data.qvel[arm.dof_adr] = v
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    jac = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, arm.tool_site_id)
    jac_dot = np.zeros((3, model.nv))
    tool = data.site_xpos[arm.tool_site_id].copy()
    mujoco.mj_jacDot(model, data, jac_dot, None, tool, arm.tip_body_id)
    return {
        "mass": mass[dofs],
        "bias": data.qfrc_bias[arm.dof_adr].copy(),
        "gravity": gravity,
        "point": tool,
        "jacobian": jac[:, arm.dof_adr],
        "jdqd": jac_dot @ data.qvel,
    }


def pinocchio_quantities(pmodel, pdata, point, angles, v):
    """Pinocchio's quantities at (angles, v)."""
    q = pinocchio_q(pmodel, angles)
    zero = np.zeros(pmodel.nv)
    mass = pin.crba(pmodel, pdata, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    bias = pin.rnea(pmodel, pdata, q, v, zero).copy()
    gravity = pin.computeGeneralizedGravity(pmodel, pdata, q).copy()
    pin.computeJointJacobians(pmodel, pdata, q)
    pin.updateFramePlacements(pmodel, pdata)
    jac = pin.getFrameJacobian(pmodel, pdata, point, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    tool = pdata.oMf[point].translation.copy()
    pin.forwardKinematics(pmodel, pdata, q, v, zero)
    jdqd = pin.getFrameClassicalAcceleration(
        pmodel, pdata, point, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    ).linear.copy()
    return {
        "mass": mass,
        "bias": bias,
        "gravity": gravity,
        "point": tool,
        "jacobian": jac[:3, :].copy(),
        "jdqd": jdqd,
    }


def pathfollow_quantities(pf_arm, angles, v):
    """pathfollow's quantities at (angles, v)."""
    return {
        "mass": pf_arm.mass_matrix(angles),
        "bias": pf_arm.bias(angles, v),
        "gravity": pf_arm.gravity_torques(angles),
        "point": pf_arm.tool_position(angles),
        "jacobian": pf_arm.jacobian(angles),
        "jdqd": pf_arm.jdot_qdot(angles, v),
    }


def compare(arm, pmodel, point, samples=SAMPLES):
    """Max relative error of MuJoCo against Pinocchio, per quantity, over random states."""
    data = mujoco.MjData(arm.model)
    pdata = pmodel.createData()
    worst = dict.fromkeys(QUANTITIES, 0.0)
    for angles, v in random_states(arm.lower, arm.upper, samples):
        mj = mujoco_quantities(arm, data, angles, v)
        ref = pinocchio_quantities(pmodel, pdata, point, angles, v)
        for key in QUANTITIES:
            worst[key] = max(worst[key], relative(mj[key], ref[key]))
    return worst


@pytest.mark.parametrize("tip_offset", OFFSETS, ids=["link-origin", "offset"])
@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_rigid_body_quantities_agree_with_pinocchio(robot, tip_offset):
    arm = build_plant(robot, tip_offset=tip_offset)
    pmodel, point = build_pinocchio(robot, tip_offset)
    worst = compare(arm, pmodel, point)
    print(f"{robot} offset {tip_offset}: " + ", ".join(f"{k} {e:.1e}" for k, e in worst.items()))
    assert all(error <= TOLERANCE for error in worst.values()), worst


def test_locked_revolute_joint_agrees_with_pinocchio():
    """A hinge locked off zero (the Panda's fingers only exercise the prismatic case)."""
    locked = {"wrist_2_joint": 0.7, "elbow_joint": -1.1}
    offset = OFFSETS[1]
    arm = build_plant("ur5", locked=locked, tip_offset=offset)
    assert arm.joint_names == (
        "shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_3_joint"
    )
    pmodel, point = build_pinocchio("ur5", offset, locked=locked)
    worst = compare(arm, pmodel, point)
    assert all(error <= TOLERANCE for error in worst.values()), worst


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_joints_limits_and_actuators_follow_the_urdf(robot):
    arm = build_plant(robot)
    model = arm.model
    pmodel, _ = build_pinocchio(robot, OFFSETS[0])
    assert list(arm.joint_names) == [pmodel.names[j] for j in range(1, pmodel.njoints)]
    np.testing.assert_array_equal(arm.qpos_adr, np.arange(arm.nv))
    np.testing.assert_array_equal(arm.dof_adr, np.arange(arm.nv))
    one_dof = [j.idx_v for j in pmodel.joints[1:] if j.nq == 1]
    idx_q = [j.idx_q for j in pmodel.joints[1:] if j.nq == 1]
    np.testing.assert_array_equal(arm.lower[one_dof], pmodel.lowerPositionLimit[idx_q])
    np.testing.assert_array_equal(arm.upper[one_dof], pmodel.upperPositionLimit[idx_q])
    continuous = [j.idx_v for j in pmodel.joints[1:] if j.nq == 2]
    assert np.all(arm.lower[continuous] == -np.inf) and np.all(arm.upper[continuous] == np.inf)
    np.testing.assert_array_equal(arm.effort, pmodel.effortLimit)

    assert model.nu == arm.nv
    assert model.ngeom == 0 and model.neq == 0
    for joint, actuator in enumerate(arm.actuator_ids):
        assert model.actuator_trntype[actuator] == mujoco.mjtTrn.mjTRN_JOINT
        assert model.actuator_trnid[actuator, 0] == joint
        np.testing.assert_array_equal(model.actuator_gear[actuator], [1, 0, 0, 0, 0, 0])
        assert model.actuator_gaintype[actuator] == mujoco.mjtGain.mjGAIN_FIXED
        assert model.actuator_gainprm[actuator, 0] == 1.0
        assert model.actuator_biastype[actuator] == mujoco.mjtBias.mjBIAS_NONE
        assert not model.actuator_ctrllimited[actuator]


def test_fingers_are_locked_at_the_given_opening():
    arm = build_plant("panda")
    model = arm.model
    assert model.njnt == 7
    for body, side in (("panda_leftfinger", 1.0), ("panda_rightfinger", -1.0)):
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        # Prismatic along ±y of the joint frame, whose origin is 0.0584 above the hand.
        np.testing.assert_allclose(model.body_pos[bid], [0.0, side * 0.02, 0.0584], atol=1e-15)
        np.testing.assert_array_equal(model.body_quat[bid], [1.0, 0.0, 0.0, 0.0])
    for body in ("panda_hand_tcp", "panda_link8", "panda_hand"):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) >= 0


def test_plant_options():
    arm = build_plant("panda", gravity=(0.0, 0.0, -9.81), timestep=0.0005, integrator="Euler")
    opt = arm.model.opt
    np.testing.assert_array_equal(opt.gravity, [0.0, 0.0, -9.81])
    assert opt.timestep == 0.0005
    assert opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    assert opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    default = build_plant("panda")
    assert default.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert default.model.opt.timestep == 0.001
    np.testing.assert_array_equal(default.model.opt.gravity, [0.0, 0.0, -9.81])
    with pytest.raises(ValueError, match="'leapfrog'"):
        build_plant("panda", integrator="leapfrog")


def test_joint_effects_default_to_zero():
    """The Panda URDF's <dynamics damping="0.003"> (0.3 on the fingers) does not leak in."""
    model = build_plant("panda").model
    np.testing.assert_array_equal(model.dof_damping, np.zeros(7))
    np.testing.assert_array_equal(model.dof_dampingpoly, np.zeros_like(model.dof_dampingpoly))
    np.testing.assert_array_equal(model.dof_armature, np.zeros(7))
    np.testing.assert_array_equal(model.dof_frictionloss, np.zeros(7))
    np.testing.assert_array_equal(model.jnt_stiffness, np.zeros(7))


def test_joint_effects_land_in_the_model():
    model = build_plant("panda", armature=0.1, damping=0.5, frictionloss=0.2).model
    np.testing.assert_array_equal(model.dof_armature, np.full(7, 0.1))
    np.testing.assert_array_equal(model.dof_damping, np.full(7, 0.5))
    np.testing.assert_array_equal(model.dof_frictionloss, np.full(7, 0.2))

    per_joint = np.linspace(0.1, 0.7, 7)
    model = build_plant(
        "panda", armature=per_joint, damping=2 * per_joint, frictionloss=3 * per_joint
    ).model
    np.testing.assert_array_equal(model.dof_armature, per_joint)
    np.testing.assert_array_equal(model.dof_damping, 2 * per_joint)
    np.testing.assert_array_equal(model.dof_frictionloss, 3 * per_joint)

    # The armature is part of M, which otherwise stays Pinocchio's.
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((7, 7))
    mujoco.mj_fullM(model, data, mass)
    pmodel, _ = build_pinocchio("panda", OFFSETS[0])
    ref = pin.crba(pmodel, pmodel.createData(), np.zeros(7))
    ref = np.triu(ref) + np.triu(ref, 1).T + np.diag(per_joint)
    assert relative(mass, ref) <= TOLERANCE

    with pytest.raises(ValueError, match="damping has 3 values for 7 moving joints"):
        build_plant("panda", damping=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="armature"):
        build_plant("panda", armature=-0.1)


def test_ctrl_is_the_joint_torque_clamped_at_the_effort_limit():
    arm = build_plant("panda")
    data = mujoco.MjData(arm.model)
    tau = np.array([10.0, -20.0, 30.0, -40.0, 5.0, -6.0, 7.0])
    data.ctrl[arm.actuator_ids] = tau
    mujoco.mj_forward(arm.model, data)
    np.testing.assert_array_equal(data.qfrc_actuator[arm.dof_adr], tau)

    data.ctrl[arm.actuator_ids] = 2.0 * arm.effort * np.sign(tau)
    mujoco.mj_forward(arm.model, data)
    np.testing.assert_array_equal(data.qfrc_actuator[arm.dof_adr], arm.effort * np.sign(tau))


def test_one_step_from_rest_integrates_pinocchio_forward_dynamics():
    """Zero torque, gravity on, v = 0: the step must follow q̈ = M⁻¹(−G) = aba(q, 0, 0).

    Euler: qacc is that acceleration, v₁ = h q̈ and q₁ = q₀ + h v₁ (semi-implicit).
    RK4 (the default): from rest and without damping the motion is even in time, so
    v(h) = h a₀ + h³/6 ä₀ + O(h⁵) and q(h) = q₀ + h²/2 a₀ + h⁴/24 ä₀ + O(h⁶), where
    a = aba(q, v, 0) and ä₀ = ∂a/∂q a₀ + ∂²a/∂v²[a₀, a₀]; the bias being quadratic in v,
    ∂²a/∂v²[a₀, a₀] = −2 M⁻¹ (rnea(q, a₀, 0) − G).
    """
    q0 = np.array([0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.8])
    zero = np.zeros(7)
    pmodel, _ = build_pinocchio("panda", OFFSETS[0])
    pdata = pmodel.createData()
    a0 = pin.aba(pmodel, pdata, q0, zero, zero).copy()
    pin.computeABADerivatives(pmodel, pdata, q0, zero, zero)
    daba_dq = pdata.ddq_dq.copy()
    gravity = pin.computeGeneralizedGravity(pmodel, pdata, q0).copy()
    mass = pin.crba(pmodel, pdata, q0)
    mass = np.triu(mass) + np.triu(mass, 1).T
    snap = daba_dq @ a0 - 2.0 * np.linalg.solve(
        mass, pin.rnea(pmodel, pdata, q0, a0, zero) - gravity
    )

    h = 0.001
    arm = build_plant("panda", integrator="Euler", timestep=h)
    data = mujoco.MjData(arm.model)
    data.qpos[arm.qpos_adr] = q0
    mujoco.mj_forward(arm.model, data)
    mj_mass = np.zeros((7, 7))
    mujoco.mj_fullM(arm.model, data, mj_mass)
    own = np.linalg.solve(mj_mass, -data.qfrc_bias)
    mujoco.mj_step(arm.model, data)
    assert relative(data.qacc, own) <= 1e-12
    assert relative(data.qacc, a0) <= TOLERANCE
    assert relative(data.qvel, h * data.qacc) <= 1e-15
    assert position_error(data.qpos, q0, h * data.qvel) <= TOLERANCE

    arm = build_plant("panda", timestep=h)
    data = mujoco.MjData(arm.model)
    data.qpos[arm.qpos_adr] = q0
    mujoco.mj_step(arm.model, data)
    assert relative(data.qvel, h * a0 + h**3 / 6 * snap) <= TOLERANCE
    assert position_error(data.qpos, q0, h**2 / 2 * a0 + h**4 / 24 * snap) <= TOLERANCE
    # The h³ term is resolved: without it the velocity is off by ~1e-5 relative.
    assert relative(data.qvel, h * a0) > 1e3 * TOLERANCE


def test_unknown_names_are_rejected():
    with pytest.raises(ValueError, match="'panda_hand_tpc'"):
        build_plant("panda", tip_link="panda_hand_tpc")
    with pytest.raises(ValueError, match="'panda_finger_joint3'"):
        build_plant("panda", locked={"panda_finger_joint3": 0.0})
    with pytest.raises(ValueError, match="'panda_hand_joint'"):
        build_plant("panda", locked={"panda_hand_joint": 0.0})


# --- The pathfollow leg: the library's own model against both references. ---------------

#: The three-way cases: (robot, locked joints or None for the robot's own, tip offset).
THREE_WAY = {
    "panda": ("panda", None, OFFSETS[1]),
    "panda-link-origin": ("panda", None, OFFSETS[0]),
    "ur5": ("ur5", None, OFFSETS[1]),
    "ur5-link-origin": ("ur5", None, OFFSETS[0]),
    "ur5-locked-hinges": ("ur5", {"wrist_2_joint": 0.7, "elbow_joint": -1.1}, OFFSETS[1]),
    "kinova": ("kinova", None, OFFSETS[1]),
}


def native():
    """The pathfollow package, or a skip when its native extension is not built."""
    pytest.importorskip("pathfollow._native")
    import pathfollow

    return pathfollow


def build_three(robot, locked, tip_offset):
    """pathfollow's Arm, the MuJoCo plant and the Pinocchio model of the same arm, all three
    from the URDF text the library embeds (checked equal to the file in robots/)."""
    pathfollow = native()
    spec = ROBOTS[robot]
    locked = spec["locked"] if locked is None else locked
    text = pathfollow.robot_urdf(robot)
    assert text == urdf_text(robot), f"the embedded {robot} URDF is not robots/{robot}.urdf"
    pf_arm = pathfollow.Arm(
        robot, tip_link=spec["tip_link"], tip_offset=list(tip_offset), locked=locked,
        gravity=9.81,
    )
    mj_arm = plant.build_model(
        text, tip_link=spec["tip_link"], locked=locked, tip_offset=tip_offset
    )
    pmodel, point = build_pinocchio(robot, tip_offset, locked=locked)
    return pf_arm, mj_arm, pmodel, point


@pytest.mark.parametrize("case", sorted(THREE_WAY))
def test_pathfollow_agrees_with_pinocchio_and_mujoco(case):
    robot, locked, tip_offset = THREE_WAY[case]
    pf_arm, mj_arm, pmodel, point = build_three(robot, locked, tip_offset)

    # Same joints in the same order, so no permutation is needed.
    names = [pmodel.names[j] for j in range(1, pmodel.njoints)]
    assert list(pf_arm.joint_names) == names == list(mj_arm.joint_names)
    assert pf_arm.dof == mj_arm.nv == pmodel.nv
    lower, upper = pf_arm.joint_limits
    np.testing.assert_array_equal(lower, mj_arm.lower)
    np.testing.assert_array_equal(upper, mj_arm.upper)

    data = mujoco.MjData(mj_arm.model)
    pdata = pmodel.createData()
    worst = {pair: dict.fromkeys(QUANTITIES, 0.0) for pair in ("pin", "mujoco", "mj-pin")}
    for angles, v in random_states(lower, upper):
        pf = pathfollow_quantities(pf_arm, angles, v)
        mj = mujoco_quantities(mj_arm, data, angles, v)
        ref = pinocchio_quantities(pmodel, pdata, point, angles, v)
        for key in QUANTITIES:
            assert pf[key].shape == ref[key].shape, key
            worst["pin"][key] = max(worst["pin"][key], relative(pf[key], ref[key]))
            worst["mujoco"][key] = max(worst["mujoco"][key], relative(pf[key], mj[key]))
            worst["mj-pin"][key] = max(worst["mj-pin"][key], relative(mj[key], ref[key]))
    for pair, errors in worst.items():
        print(f"{case} {pair}: " + ", ".join(f"{k} {e:.1e}" for k, e in errors.items()))
    assert all(e <= TOLERANCE for errors in worst.values() for e in errors.values()), worst


def test_arm_rejects_bad_input_with_python_exceptions():
    """Bad input to Arm raises a clear exception (never a crash or a Rust panic)."""
    pathfollow = native()
    panda = ROBOTS["panda"]
    arm = pathfollow.Arm(
        "panda", tip_link=panda["tip_link"], locked=panda["locked"], gravity=9.81
    )
    n = arm.dof
    good = np.zeros(n)
    short, long_ = np.zeros(n - 1), np.zeros(n + 1)
    with_nan = good.copy()
    with_nan[3] = np.nan
    with_inf = good.copy()
    with_inf[0] = -np.inf

    one_argument = (arm.mass_matrix, arm.gravity_torques, arm.tool_position, arm.jacobian)
    two_arguments = (arm.bias, arm.jdot_qdot)
    for method in one_argument:
        for bad in (short, long_, np.zeros(0)):
            with pytest.raises(ValueError, match=f"q has {len(bad)} entries, expected {n}"):
                method(bad)
        with pytest.raises(ValueError, match=r"q\[3\] = NaN is not finite"):
            method(with_nan)
        with pytest.raises(ValueError, match=r"q\[0\] = -inf is not finite"):
            method(with_inf)
    for method in two_arguments:
        with pytest.raises(ValueError, match=f"q has {n - 1} entries"):
            method(short, good)
        with pytest.raises(ValueError, match=f"qd has {n + 1} entries"):
            method(good, long_)
        with pytest.raises(ValueError, match="not finite"):
            method(with_nan, good)
        with pytest.raises(ValueError, match=r"qd\[3\] = NaN is not finite"):
            method(good, with_nan)
    # The arm still works after all that.
    assert np.all(np.isfinite(arm.bias(good, good)))

    with pytest.raises(pathfollow.UrdfError, match="panda_hand_tpc") as raised:
        pathfollow.Arm("panda", tip_link="panda_hand_tpc", locked=panda["locked"])
    assert isinstance(raised.value, ValueError)
    assert issubclass(pathfollow.UrdfError, ValueError)
    assert pathfollow.UrdfError is pathfollow.errors.UrdfError
    with pytest.raises(pathfollow.UrdfError, match="panda_finger_joint3"):
        pathfollow.Arm("panda", tip_link=panda["tip_link"], locked={"panda_finger_joint3": 0.0})
    # The fingers mimic each other: the Panda does not load unless they are locked.
    with pytest.raises(pathfollow.UrdfError, match="mimic"):
        pathfollow.Arm("panda", tip_link=panda["tip_link"])
    with pytest.raises(pathfollow.UrdfError):
        pathfollow.Arm('<robot name="broken"><link', tip_link="base")

    missing = ROOT / "robots" / "no_such_robot.urdf"
    assert not missing.exists()
    with pytest.raises(FileNotFoundError, match="no_such_robot.urdf"):
        pathfollow.Arm(str(missing), tip_link="ee_link")
    # A URDF file path works like the embedded text.
    from_file = pathfollow.Arm(str(ROOT / ROBOTS["ur5"]["urdf"]), tip_link="ee_link")
    from_name = pathfollow.Arm("ur5", tip_link="ee_link")
    q = np.linspace(-1.0, 1.0, from_file.dof)
    np.testing.assert_array_equal(from_file.mass_matrix(q), from_name.mass_matrix(q))
