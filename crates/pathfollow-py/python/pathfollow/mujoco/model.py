"""MuJoCo plant model of a URDF arm, for closed-loop tests of the pathfollow controller.

The plant must have exactly the rigid-body dynamics the controller's model has (the URDF's
masses, inertias and kinematics), plus only the effects the test asks for (armature, viscous
damping, dry friction). MuJoCo's URDF importer is therefore told to keep every URDF number as
it is:

* ``<visual>``/``<collision>`` (and with them every ``<mesh>``) are removed, so no mesh files
  are needed and no geoms exist: nothing can collide, and no inertia can come from geometry;
* a ``<mujoco><compiler .../></mujoco>`` extension sets ``inertiafromgeom="false"`` (the
  URDF's ``<inertial>`` is used as is), ``balanceinertia="false"`` (no "fixing" of inertias
  that violate the triangle inequality), ``fusestatic="false"`` (links behind fixed joints,
  such as ``panda_hand_tcp`` or ``ee_link``, stay bodies) and ``discardvisual="true"``;
* the importer's joint damping and friction (from URDF ``<dynamics>``) are overwritten by
  the values passed here (zero by default);
* every ``<mimic>`` is removed, as Pinocchio's ``buildModelFromUrdf`` ignores it by default:
  a mimicking joint is either locked or an independent joint.

Locked joints become part of the rigid body at the locked value. Gravity is set explicitly
(pathfollow uses 9.81, not 9.80665), contacts are disabled, and the joint limits are the
URDF's (as MuJoCo limit constraints, inactive inside the limits).

Actuation: one ``motor`` actuator per moving joint (gear 1, ``ctrl`` unlimited), so
``data.ctrl[actuator_ids] = tau`` applies the joint torques ``tau``. The URDF's effort limit
stays what MuJoCo's importer makes of it, the joint's ``actuatorfrcrange``: MuJoCo clamps the
actuator force of a joint there, as the real drive would. The controller saturates its own
torques to the same limits, so the clamp only acts if the controller oversteps them.

This module imports nothing from ``pathfollow`` (in particular not its native extension) so
that it can be loaded on its own, e.g. by file path.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

#: Name of the site added at the tool point.
TOOL_SITE = "tool_point"

_ONE_DOF = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)


@dataclass(frozen=True)
class ArmPlantModel:
    """A compiled MuJoCo model of an arm and the indices a simulation loop needs.

    All per-joint arrays are in the order of ``joint_names``, which is MuJoCo's joint (and
    qpos/qvel) order: the depth-first order of the URDF tree, i.e. the chain order of a
    serial arm, the same as Pinocchio's.
    """

    model: mujoco.MjModel
    #: Names of the moving (not locked) joints.
    joint_names: tuple[str, ...]
    #: ``data.qpos[qpos_adr]`` are the joint positions (rad or m).
    qpos_adr: np.ndarray
    #: ``data.qvel[dof_adr]``, ``data.qacc[dof_adr]``, ``data.qfrc_*[dof_adr]``.
    dof_adr: np.ndarray
    #: ``data.ctrl[actuator_ids]`` are the joint torques (N·m or N).
    actuator_ids: np.ndarray
    #: Body of the tip link.
    tip_body_id: int
    #: Site at the tool point: the tip link's origin plus ``tip_offset`` (tip-link coordinates).
    tool_site_id: int
    tip_offset: tuple[float, float, float]
    #: Position limits; ``-inf``/``inf`` for an unlimited (URDF ``continuous``) joint.
    lower: np.ndarray
    upper: np.ndarray
    #: Effort limits (the joints' ``actuatorfrcrange``); ``inf`` where the URDF gives none.
    effort: np.ndarray

    @property
    def nv(self) -> int:
        """Number of moving joints."""
        return len(self.joint_names)


def build_model(
    urdf_text: str,
    *,
    tip_link: str,
    locked: Mapping[str, float] | None = None,
    tip_offset: Sequence[float] = (0.0, 0.0, 0.0),
    armature: float | Sequence[float] = 0.0,
    damping: float | Sequence[float] = 0.0,
    frictionloss: float | Sequence[float] = 0.0,
    gravity: Sequence[float] = (0.0, 0.0, -9.81),
    timestep: float = 0.001,
    integrator: str = "RK4",
) -> ArmPlantModel:
    """Build the MuJoCo plant of the URDF arm ``urdf_text``.

    Args:
        urdf_text: the URDF document (text, not a path; meshes are not needed).
        tip_link: the link whose frame carries the tool point.
        locked: joint name -> value (rad or m) for joints made rigid at that value.
        tip_offset: the tool point in ``tip_link`` coordinates.
        armature: rotor inertia added to each moving joint (kg·m² or kg); a scalar for all
            joints or one value per moving joint in ``joint_names`` order.
        damping: viscous joint damping (N·m·s/rad or N·s/m), scalar or per joint.
        frictionloss: dry joint friction (N·m or N), scalar or per joint. MuJoCo models it as
            a constraint, solved by its constraint solver.
        gravity: world gravity (m/s²).
        timestep: integration step (s).
        integrator: a MuJoCo integrator name, case-insensitive: ``"Euler"``, ``"RK4"``,
            ``"implicit"``, ``"implicitfast"`` or ``"discrete"``. RK4 is the default: the
            plant is smooth (no contacts), and at 1 ms a closed-loop Panda motion (PD about
            a 0.3 rad, 0.5 Hz sine) stays within 0.4 µm at the tool point over 2 s of a
            10 µs RK4 reference, where Euler and implicitfast are 1 mm off. It costs about
            17 µs a step for the Panda (Euler 5 µs, implicitfast 5.5 µs; 23, 8 and 8 µs
            with frictionloss, whose constraints the solver handles in every RK4 stage;
            medians over 10^4 steps, MuJoCo 4.1 on an AMD EPYC core).

    Raises:
        ValueError: a locked joint or the tip link is not in the URDF, a locked joint is
            not revolute/continuous/prismatic, a per-joint sequence has the wrong length, a
            value is negative, the timestep is not positive, or the integrator is unknown.
    """
    locked = dict(locked or {})
    integrator_enum = _integrator(integrator)
    offset = _vector3(tip_offset, "tip_offset")
    if not timestep > 0.0:
        raise ValueError(f"timestep must be positive, got {timestep!r}")

    spec = mujoco.MjSpec.from_string(_prepare_urdf(urdf_text, locked, tip_link))
    for name, value in locked.items():
        _lock_joint(spec, spec.joint(name), float(value))

    joints = list(_joints_depth_first(spec.worldbody))
    for joint in joints:
        if joint.type not in _ONE_DOF:
            raise ValueError(
                f"joint {joint.name!r} is not revolute, continuous or prismatic; only "
                "one-dof joints are supported"
            )
    names = [joint.name for joint in joints]
    per_joint = zip(
        joints,
        _per_joint(armature, "armature", len(joints)),
        _per_joint(damping, "damping", len(joints)),
        _per_joint(frictionloss, "frictionloss", len(joints)),
    )
    for joint, joint_armature, joint_damping, joint_frictionloss in per_joint:
        joint.armature = joint_armature
        # The polynomial (quadratic, cubic) damping terms stay zero: linear damping only.
        joint.damping = [joint_damping, 0.0, 0.0]
        joint.frictionloss = joint_frictionloss
        spec.add_actuator(
            name=joint.name,
            target=joint.name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
        ).set_to_motor()

    spec.body(tip_link).add_site(name=TOOL_SITE, pos=list(offset))
    spec.option.gravity = [float(g) for g in _vector3(gravity, "gravity")]
    spec.option.timestep = float(timestep)
    spec.option.integrator = integrator_enum
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    model = spec.compile()

    joint_ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
    if joint_ids != list(range(model.njnt)):
        # The per-joint values above were given in _joints_depth_first's order, which must
        # be MuJoCo's numbering (depth-first over the body tree).
        raise RuntimeError(f"MuJoCo numbered the joints {joint_ids}, not depth-first")
    limited = model.jnt_limited[joint_ids].astype(bool)
    frc_limited = model.jnt_actfrclimited[joint_ids].astype(bool)
    return ArmPlantModel(
        model=model,
        joint_names=tuple(names),
        qpos_adr=model.jnt_qposadr[joint_ids].copy(),
        dof_adr=model.jnt_dofadr[joint_ids].copy(),
        actuator_ids=np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
        ),
        tip_body_id=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tip_link),
        tool_site_id=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, TOOL_SITE),
        tip_offset=tuple(float(x) for x in offset),
        lower=np.where(limited, model.jnt_range[joint_ids, 0], -np.inf),
        upper=np.where(limited, model.jnt_range[joint_ids, 1], np.inf),
        effort=np.where(frc_limited, model.jnt_actfrcrange[joint_ids, 1], np.inf),
    )


def _prepare_urdf(urdf_text: str, locked: Mapping[str, float], tip_link: str) -> str:
    """The URDF without geometry and mimics, with the compiler extension; names checked.

    The names are checked here, against the URDF itself, so that the error names what the
    caller wrote rather than what MuJoCo's importer made of it.
    """
    root = ET.fromstring(urdf_text)
    if root.tag != "robot":
        raise ValueError(f"not a URDF: the root element is <{root.tag}>, not <robot>")
    links = {link.get("name") for link in root.findall("link")}
    joints = {joint.get("name"): joint.get("type") for joint in root.findall("joint")}
    if tip_link not in links:
        raise ValueError(f"tip link {tip_link!r} is not a link of the URDF")
    for name in locked:
        if name not in joints:
            raise ValueError(f"locked joint {name!r} is not a joint of the URDF")
        if joints[name] not in ("revolute", "continuous", "prismatic"):
            raise ValueError(
                f"locked joint {name!r} is {joints[name]!r}; only revolute, continuous and "
                "prismatic joints can be locked"
            )

    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    for joint in root.findall("joint"):
        for mimic in joint.findall("mimic"):
            joint.remove(mimic)
    # An extension the URDF brings (mesh directories, other compiler flags) is replaced:
    # these settings are what make the model the URDF's.
    for extension in root.findall("mujoco"):
        root.remove(extension)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(
        extension,
        "compiler",
        discardvisual="true",
        fusestatic="false",
        balanceinertia="false",
        inertiafromgeom="false",
    )
    return ET.tostring(root, encoding="unicode")


def _lock_joint(spec: mujoco.MjSpec, joint: mujoco.MjsJoint, value: float) -> None:
    """Make ``joint`` rigid at ``value``: move its body to where the joint puts it, delete it.

    The body's pose is (pos, quat) in its parent; the joint acts about/along the unit
    ``axis`` through ``joint.pos``, both in body coordinates. At ``value``, a slide joint
    translates the body by ``value * axis`` and a hinge rotates it by ``value`` about the
    axis through ``joint.pos`` (the URDF importer puts it at the body origin).
    """
    body = joint.parent
    axis = np.asarray(joint.axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    quat = np.asarray(body.quat, dtype=float)
    if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        shift = value * axis
    else:
        rotation = np.empty(4)
        mujoco.mju_axisAngle2Quat(rotation, axis, value)
        pivot = np.asarray(joint.pos, dtype=float)
        rotated_pivot = np.empty(3)
        mujoco.mju_rotVecQuat(rotated_pivot, pivot, rotation)
        shift = pivot - rotated_pivot
        new_quat = np.empty(4)
        mujoco.mju_mulQuat(new_quat, quat, rotation)
        body.quat = new_quat
    shift_in_parent = np.empty(3)
    mujoco.mju_rotVecQuat(shift_in_parent, shift, quat)
    body.pos = np.asarray(body.pos, dtype=float) + shift_in_parent
    spec.delete(joint)


def _joints_depth_first(body: mujoco.MjsBody):
    """The joints of the subtree of ``body`` in MuJoCo's numbering order."""
    yield from body.joints
    for child in body.bodies:
        yield from _joints_depth_first(child)


def _per_joint(value: float | Sequence[float], what: str, n: int) -> list[float]:
    """``value`` broadcast to ``n`` joints, checked non-negative."""
    values = np.asarray(value, dtype=float)
    if values.ndim == 0:
        values = np.full(n, float(values))
    if values.shape != (n,):
        raise ValueError(f"{what} has {values.size} values for {n} moving joints")
    if not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise ValueError(f"{what} must be finite and non-negative, got {values.tolist()}")
    return values.tolist()


def _vector3(value: Sequence[float], what: str) -> np.ndarray:
    """``value`` as a finite 3-vector."""
    vector = np.asarray(value, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    return vector


def _integrator(name: str) -> mujoco.mjtIntegrator:
    """The integrator called ``name``, case-insensitive ("RK4" for ``mjINT_RK4``)."""
    members = {
        member.lower().removeprefix("mjint_"): value
        for member, value in mujoco.mjtIntegrator.__members__.items()
    }
    try:
        return members[name.lower()]
    except KeyError:
        raise ValueError(
            f"unknown integrator {name!r}; MuJoCo has {sorted(members)}"
        ) from None
