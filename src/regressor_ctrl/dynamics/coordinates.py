r"""Angle coordinates for continuous joints, and the joints a vector-space ``q`` excludes.

Pinocchio stores a continuous (unbounded revolute) joint as a unit complex number
``(cos theta, sin theta)``: ``nq = 2``, ``nv = 1``. A user, a trajectory and a tracking
error think of it as one unbounded angle ``theta`` (rad). :func:`angle_coordinates`
rebuilds a Pinocchio model with every continuous joint replaced by a revolute joint of the
same axis and no position limit: the two joints have the same motion (a rotation
``R(axis, theta)``), the same motion subspace and the same velocity, so every kinematic
and dynamic quantity is identical at ``q_angle`` and at its image ``(cos, sin)``, while
``q`` becomes a vector of ``nv`` numbers. Errors ``q - q_d`` are differences of angles and
never jump by ``2 pi``; nothing wraps an angle (a joint that turned twice is at ``4 pi``).
``docs/coordinates.md`` explains the choice.

:func:`non_euclidean_joints` lists the joints whose configuration is not a vector
(free-flyer, spherical, planar: a quaternion or a unit complex number with ``nq > nv``)
that remain after the conversion; controllers and the simulator refuse them by name.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

__all__ = [
    "CONTINUOUS_JOINT_TYPES",
    "JOINT_KIND_NAMES",
    "angle_configuration",
    "angle_coordinates",
    "joint_kind",
    "non_euclidean_joints",
    "pinocchio_configuration",
    "require_vector_configuration",
]

#: Pinocchio's continuous joints (``shortname()``), ``nq = 2`` and ``nv = 1``.
CONTINUOUS_JOINT_TYPES: frozenset[str] = frozenset(
    {
        "JointModelRUBX",
        "JointModelRUBY",
        "JointModelRUBZ",
        "JointModelRevoluteUnboundedUnaligned",
    }
)

#: Readable names of the joint types that appear in messages.
JOINT_KIND_NAMES: dict[str, str] = {
    "JointModelFreeFlyer": "free-flyer",
    "JointModelSpherical": "spherical",
    "JointModelSphericalZYX": "spherical (ZYX)",
    "JointModelPlanar": "planar",
    "JointModelTranslation": "translation",
    "JointModelRUBX": "continuous",
    "JointModelRUBY": "continuous",
    "JointModelRUBZ": "continuous",
    "JointModelRevoluteUnboundedUnaligned": "continuous",
}

#: Position limit of a converted continuous joint: Pinocchio's "no limit" value.
_NO_LIMIT = float(np.finfo(np.float64).max)


def joint_kind(shortname: str) -> str:
    """Readable joint type, e.g. ``"free-flyer"`` for ``"JointModelFreeFlyer"``."""
    return JOINT_KIND_NAMES.get(shortname, shortname.removeprefix("JointModel"))


def _revolute_of(jm: Any) -> Any:
    kind = jm.shortname()
    if kind == "JointModelRUBX":
        return pin.JointModelRX()
    if kind == "JointModelRUBY":
        return pin.JointModelRY()
    if kind == "JointModelRUBZ":
        return pin.JointModelRZ()
    # the Python binding exposes no axis: read it from the motion subspace at angle 0
    jdata = jm.createData()
    jm.calc(jdata, np.array([1.0, 0.0]))
    axis = np.asarray(jdata.S, dtype=np.float64).reshape(6)[3:]
    return pin.JointModelRevoluteUnaligned(axis)


def angle_coordinates(model: pin.Model) -> tuple[pin.Model, list[str]]:
    """Return ``model`` with its continuous joints as unlimited revolute joints.

    Parameters
    ----------
    model : pinocchio.Model
        Any tree (not modified).

    Returns
    -------
    new_model : pinocchio.Model
        The same model (names, placements, inertias, frames, limits, armature, damping,
        friction, gravity) where each continuous joint, ``(cos, sin)`` with ``nq = 2``,
        is a revolute joint about the same axis with ``nq = 1`` and position limits
        ``+-1.8e308`` (Pinocchio's "unlimited"). ``model`` itself when it has no
        continuous joint.
    continuous : list of str
        Names of the converted joints, in joint order.
    """
    continuous = [
        model.names[j]
        for j in range(1, model.njoints)
        if model.joints[j].shortname() in CONTINUOUS_JOINT_TYPES
    ]
    if not continuous:
        return model, []
    new = pin.Model()
    new.name = model.name
    new.gravity = pin.Motion(model.gravity)
    lo_q, hi_q = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    margin = np.asarray(model.positionLimitMargin)
    arrays = {
        k: np.asarray(getattr(model, k))
        for k in (
            "lowerEffortLimit",
            "upperEffortLimit",
            "lowerVelocityLimit",
            "upperVelocityLimit",
            "lowerDryFrictionLimit",
            "upperDryFrictionLimit",
            "damping",
        )
    }
    for j in range(1, model.njoints):
        jm = model.joints[j]
        iq, nq, iv, nv = jm.idx_q, jm.nq, jm.idx_v, jm.nv
        sv = slice(iv, iv + nv)
        if jm.shortname() in CONTINUOUS_JOINT_TYPES:
            joint = _revolute_of(jm)
            lo, hi, mg = np.array([-_NO_LIMIT]), np.array([_NO_LIMIT]), np.zeros(1)
        else:
            joint = jm
            sq = slice(iq, iq + nq)
            lo, hi, mg = lo_q[sq].copy(), hi_q[sq].copy(), margin[sq].copy()
        jid = new.addJoint(
            int(model.parents[j]),
            joint,
            model.jointPlacements[j],
            model.names[j],
            arrays["lowerEffortLimit"][sv].copy(),
            arrays["upperEffortLimit"][sv].copy(),
            arrays["lowerVelocityLimit"][sv].copy(),
            arrays["upperVelocityLimit"][sv].copy(),
            lo,
            hi,
            mg,
            arrays["lowerDryFrictionLimit"][sv].copy(),
            arrays["upperDryFrictionLimit"][sv].copy(),
            arrays["damping"][sv].copy(),
        )
        new.appendBodyToJoint(jid, model.inertias[j], pin.SE3.Identity())
    for f in list(model.frames)[1:]:  # frame 0 ("universe") exists in every model
        new.addFrame(
            pin.Frame(f.name, f.parentJoint, f.parentFrame, f.placement, f.type, f.inertia),
            False,
        )
    new.armature = np.array(model.armature)
    new.rotorInertia = np.array(model.rotorInertia)
    new.rotorGearRatio = np.array(model.rotorGearRatio)
    for entry in list(model.referenceConfigurations):
        new.referenceConfigurations[entry.key()] = angle_configuration(model, entry.data())
    return new, continuous


def angle_configuration(model: pin.Model, q: Any) -> np.ndarray:
    """Map a configuration of ``model`` (``(cos, sin)`` pairs) to angle coordinates.

    ``theta = atan2(sin, cos)`` in ``(-pi, pi]`` for each continuous joint; other
    coordinates are copied. Shape ``(model.nq,)`` to ``(model.nq - n_continuous,)``.
    """
    q = np.asarray(q, dtype=np.float64)
    out = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        iq, nq = jm.idx_q, jm.nq
        if jm.shortname() in CONTINUOUS_JOINT_TYPES:
            out.append(np.array([np.arctan2(q[iq + 1], q[iq])]))
        else:
            out.append(q[iq : iq + nq])
    return np.concatenate(out) if out else np.zeros(0)


def pinocchio_configuration(model: pin.Model, q: Any) -> np.ndarray:
    """Inverse of :func:`angle_configuration`: angles to ``(cos, sin)`` pairs.

    ``model`` is the model with continuous joints; ``q`` has one angle (rad) per
    continuous joint.
    """
    q = np.asarray(q, dtype=np.float64)
    out, k = [], 0
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.shortname() in CONTINUOUS_JOINT_TYPES:
            out.append(np.array([np.cos(q[k]), np.sin(q[k])]))
            k += 1
        else:
            out.append(q[k : k + jm.nq])
            k += jm.nq
    return np.concatenate(out) if out else np.zeros(0)


def non_euclidean_joints(model: Any) -> list[tuple[str, str]]:
    """Joints whose configuration is not a vector of ``nv`` numbers: ``[(name, kind)]``.

    ``model`` is a ``pinocchio.Model`` or anything with a ``pinocchio_model`` (e.g. a
    :class:`~regressor_ctrl.dynamics.RobotModel`, whose continuous joints are already
    angles). ``kind`` is readable (``"free-flyer"``, ``"spherical"``, ``"planar"``, ...).
    Empty for models without a Pinocchio model.
    """
    pm = model if isinstance(model, pin.Model) else getattr(model, "pinocchio_model", None)
    if not isinstance(pm, pin.Model):
        return []
    return [
        (pm.names[j], joint_kind(pm.joints[j].shortname()))
        for j in range(1, pm.njoints)
        if pm.joints[j].nq != pm.joints[j].nv
    ]


def require_vector_configuration(model: Any, user: str) -> None:
    """Raise unless ``model``'s configuration is a vector of ``nv`` coordinates.

    Parameters
    ----------
    model : DynamicsModel
        The model given to a controller or to the simulator.
    user : str
        Who needs it, for the message (e.g. ``"the controllers"``).

    Raises
    ------
    UnsupportedJointError
        ``nq != nv``: the message names every free-flyer, spherical or planar joint and
        its type (the first one is the error's ``joint`` / ``joint_type``).
    ModelError
        ``nq != nv`` on a model without a Pinocchio tree to name the joints from.
    """
    from ..exceptions import ModelError, UnsupportedJointError

    nq, nv = int(model.nq), int(model.nv)
    if nq == nv:
        return
    joints = non_euclidean_joints(model)
    if not joints:
        raise ModelError(
            f"{user} need one coordinate per degree of freedom (nq == nv); this model has "
            f"nq={nq}, nv={nv}: reduce it to coordinates in a vector space"
        )
    listed = ", ".join(f"{name!r} ({kind})" for name, kind in joints)
    name, kind = joints[0]
    hint = (
        f"{user} need one coordinate per degree of freedom (q of shape (nv,)), and "
        f"{listed} {'has' if len(joints) == 1 else 'have'} a quaternion or a unit-complex "
        f"configuration (nq={nq} > nv={nv}); "
    )
    if kind == "free-flyer":
        hint += "load the robot with a fixed base (floating_base=False)"
    else:
        hint += "lock such joints (locked_joints=[...]) or replace each by 1-DoF joints"
    raise UnsupportedJointError(name, kind, hint)
