"""A rigid payload attached to a named link, and the algebra of its inertial parameters.

Conventions
-----------
A link's inertial parameters are the 10-vector of Pinocchio's dynamic parameters

    pi_link = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]      (kg, kg.m, kg.m^2)

with the first moment ``m c`` and the rotational inertia ``I_O`` taken about the origin of
the link frame, in link axes (``I_O = I_c + m (|c|^2 1 - c c^T)``, parallel-axis theorem).
The robot's parameter vector stacks one such block per moving joint body, in joint order
(``pi[10 (j - 1) : 10 j]`` is joint ``j``'s body), followed by any extra columns
(armature, friction).

Moving a rigid body's parameters from frame B to frame A, with ``X = A_X_B = (R, p)``
(a point ``x_B`` is ``x_A = R x_B + p``), is linear in the 10-vector:

    m'   = m
    h'   = R h + m p
    I_O' = R I_O R^T + 2 (p . R h) 1 - (R h) p^T - p (R h)^T + m (|p|^2 1 - p p^T)

:func:`inertial_transform_matrix` returns this map as a (10, 10) matrix; it is what lets a
payload on a link that is welded to its parent by a fixed joint be parameterised exactly in
its own link frame while adding to the parent joint body's block.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import as_real_array, as_vector, check_finite
from .._warn import warn_user
from ..exceptions import (
    InertiaError,
    InvalidInputError,
    ModelError,
    PhysicalConsistencyWarning,
    ShapeError,
    UnknownNameError,
)
from .consistency import rigid_body_violations

__all__ = [
    "LinkAttachment",
    "Payload",
    "add_payload",
    "inertial_parameter_block",
    "inertial_transform_matrix",
    "link_attachment",
]

# (row, col) of the 3x3 rotational inertia for entries 4..9 of the 10-vector.
_INERTIA_INDEX = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))


def _unpack(pi10: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Split a 10-vector into ``(m, h, I_O)``."""
    I_O = np.empty((3, 3))
    for k, (r, c) in enumerate(_INERTIA_INDEX):
        I_O[r, c] = I_O[c, r] = pi10[4 + k]
    return float(pi10[0]), np.asarray(pi10[1:4], dtype=float), I_O


def _pack(m: float, h: np.ndarray, I_O: np.ndarray) -> np.ndarray:
    """Inverse of :func:`_unpack`."""
    return np.concatenate(([m], h, [I_O[r, c] for r, c in _INERTIA_INDEX]))


def _transform_parameters(pi10: np.ndarray, R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Apply the linear change of frame of the module docstring to one 10-vector."""
    m, h, I_O = _unpack(pi10)
    Rh = R @ h
    eye = np.eye(3)
    I_new = (
        R @ I_O @ R.T
        + 2.0 * float(p @ Rh) * eye
        - np.outer(Rh, p)
        - np.outer(p, Rh)
        + m * (float(p @ p) * eye - np.outer(p, p))
    )
    return _pack(m, Rh + m * p, I_new)


def inertial_transform_matrix(placement: pin.SE3) -> np.ndarray:
    """Matrix ``T`` with ``pi_A = T @ pi_B`` for a rigid body seen from frame A or B.

    Parameters
    ----------
    placement : pinocchio.SE3
        ``A_X_B``: pose of frame B in frame A (rotation ``R``, translation ``p`` in m).

    Returns
    -------
    numpy.ndarray
        Shape (10, 10). ``T(X^-1) == T(X)^-1``; ``T(identity) == I``. Equivalent to
        ``Inertia.FromDynamicParameters(pi_B).se3Action(placement)`` for ``m > 0``, but
        linear and defined for every 10-vector (e.g. a basis vector of zero mass).
    """
    R = np.asarray(placement.rotation, dtype=float)
    p = np.asarray(placement.translation, dtype=float)
    eye = np.eye(10)
    return np.column_stack([_transform_parameters(eye[:, k], R, p) for k in range(10)])


@dataclass(frozen=True)
class LinkAttachment:
    """Where a link sits in the kinematic tree.

    Attributes
    ----------
    link : str
        Link (URDF ``<link>``) name.
    joint_id : int
        Pinocchio index of the joint whose body the link belongs to (``>= 1``).
    joint_name : str
        Name of that joint.
    placement : pinocchio.SE3
        Pose of the link frame in that joint's frame (identity unless the link is welded
        to the joint's body by one or more fixed joints).
    """

    link: str
    joint_id: int
    joint_name: str
    placement: pin.SE3


def _pinocchio_model(model: Any) -> pin.Model:
    pm = getattr(model, "pinocchio_model", None)
    if not isinstance(pm, pin.Model):
        raise ModelError(
            f"{type(model).__name__} has no pinocchio_model; payloads need a model built "
            "from a URDF or a pinocchio.Model (RobotModel.from_urdf / from_pinocchio)"
        )
    return pm


def link_names(model: Any) -> list[str]:
    """Names of the links (Pinocchio BODY frames) of ``model``, in frame order."""
    pm = _pinocchio_model(model)
    return [f.name for f in pm.frames if f.type == pin.FrameType.BODY]


def link_attachment(model: Any, link: str) -> LinkAttachment:
    """Find the joint body that carries ``link``, and the link's placement on it.

    Parameters
    ----------
    model : RobotModel
        Any model with a ``pinocchio_model``.
    link : str
        Link name as in the URDF.

    Raises
    ------
    UnknownNameError
        If ``model`` has no link called ``link`` (the message lists the links).
    InvalidInputError
        If the link is fixed to the world (a load on it exerts no joint torque).
    ModelError
        If ``model`` has no Pinocchio model.
    """
    pm = _pinocchio_model(model)
    if not isinstance(link, str):
        raise InvalidInputError(f"link must be a link name (str), got {link!r}")
    candidates = [f for f in pm.frames if f.type == pin.FrameType.BODY and f.name == link]
    if not candidates:
        raise UnknownNameError("link", link, link_names(model))
    frame = candidates[0]
    joint_id = int(frame.parentJoint)
    if joint_id == 0:
        moving = [n for n in link_names(model) if n != link and _parent_joint(pm, n) > 0]
        raise InvalidInputError(
            f"link {link!r} is rigidly fixed to the world, so a payload on it exerts no "
            f"joint torque; attach the payload to a moving link, e.g. one of {moving[-3:]}"
        )
    return LinkAttachment(link, joint_id, str(pm.names[joint_id]), pin.SE3(frame.placement))


def _parent_joint(pm: pin.Model, link: str) -> int:
    return int(pm.frames[pm.getFrameId(link, pin.FrameType.BODY)].parentJoint)


def inertial_parameter_block(model: Any, joint_id: int) -> slice:
    """Slice of ``model.parameters`` holding the 10 inertial parameters of a joint body.

    The layout is ``pi[10 (j - 1) : 10 j]`` for joint ``j``; this function checks that
    ``model.parameters`` really matches ``pinocchio_model.inertias[j]`` there.

    Raises
    ------
    ModelError
        If the model's parameter vector does not follow that layout.
    """
    pm = _pinocchio_model(model)
    if not 1 <= joint_id < pm.njoints:
        raise ModelError(f"joint index {joint_id} outside 1..{pm.njoints - 1}")
    block = slice(10 * (joint_id - 1), 10 * joint_id)
    params = np.asarray(model.parameters, dtype=float)
    expected = np.asarray(pm.inertias[joint_id].toDynamicParameters())
    if params.shape[0] < block.stop or not np.allclose(
        params[block], expected, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(expected).max())
    ):
        raise ModelError(
            f"{type(model).__name__}.parameters[{block.start}:{block.stop}] does not hold "
            f"the inertial parameters of joint {pm.names[joint_id]!r}; payload helpers "
            "need the documented layout (10 per joint body, in joint order)"
        )
    return block


@dataclass(frozen=True, eq=False, init=False)
class Payload:
    """A rigid load: mass, centre of mass and rotational inertia, in a link's frame.

    Parameters
    ----------
    mass : float
        Mass ``m`` (kg), finite and ``> 0``.
    com : array_like, shape (3,)
        Centre of mass ``c`` in the link frame (m).
    inertia : array_like, shape (3, 3)
        Rotational inertia ``I_c`` about the centre of mass, in link axes (kg.m^2);
        symmetric positive semi-definite, with principal moments satisfying the triangle
        inequalities ``I1 + I2 >= I3`` (any real body does); zero for a point mass. Judged
        with the tolerance of the load-time check (:mod:`.consistency`): refused beyond
        what rounding to 2 significant digits can do, a
        :class:`~regressor_ctrl.exceptions.PhysicalConsistencyWarning` beyond 6.

    Raises
    ------
    InertiaError
        Non-positive mass, or an inertia that no rigid body can have.
    ShapeError, NonFiniteError
        Wrong shapes, NaN or inf.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __init__(self, mass: float, com: Any = (0.0, 0.0, 0.0), inertia: Any = None):
        mass_arr = as_vector("mass", mass, 1)
        m = float(mass_arr[0])
        if not m > 0.0:
            raise InertiaError("mass", f"must be > 0 kg, got {m!r}")
        c = as_vector("com", com, 3)
        Ic = np.zeros((3, 3)) if inertia is None else as_real_array("inertia", inertia, (3, 3))
        if Ic.shape != (3, 3):
            raise ShapeError("inertia", (3, 3), Ic.shape, hint="a 3x3 matrix in kg.m^2")
        check_finite("inertia", Ic)
        scale = max(np.abs(Ic).max(), m * 1e-12, 1e-300)
        if not np.allclose(Ic, Ic.T, rtol=0.0, atol=1e-12 * scale):
            raise InertiaError("inertia", "must be symmetric")
        Ic = 0.5 * (Ic + Ic.T)
        # the load-time rules and tolerances of .consistency (docs/physical_consistency.md)
        found = rigid_body_violations("payload", m, Ic)
        for v in found:
            if not v.refused:
                continue
            if v.condition == "triangle inequality":
                raise InertiaError(
                    "inertia",
                    f"violates the triangle inequality ({v.detail}); no rigid body has "
                    "this inertia",
                )
            raise InertiaError("inertia", f"must be positive semi-definite ({v.detail})")
        if found:
            warn_user(PhysicalConsistencyWarning("payload", found))
        c.setflags(write=False)
        Ic.setflags(write=False)
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "com", c)
        object.__setattr__(self, "inertia", Ic)

    def dynamic_parameters(self) -> np.ndarray:
        """Return the 10-vector ``[m, m c, I_O]`` about the link frame origin, shape (10,).

        ``I_O = I_c + m (|c|^2 1 - c c^T)`` (parallel-axis theorem); Pinocchio's order
        (:data:`regressor_ctrl.dynamics.inertial.INERTIAL_SUFFIXES`).
        """
        m, c = self.mass, self.com
        I_O = self.inertia + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        return _pack(m, m * c, I_O)

    @classmethod
    def from_dynamic_parameters(cls, phi: Any) -> Payload:
        """Read a 10-vector about the link origin back as mass, centre of mass, inertia.

        The inverse of :meth:`dynamic_parameters`: ``c = h / m``,
        ``I_c = I_O - m (|c|^2 1 - c c^T)``. Use it to read an adapted payload estimate
        (``payload_parameters(...)`` coordinates) in physical terms.

        Parameters
        ----------
        phi : array_like, shape (10,)
            ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (SI).

        Raises
        ------
        ShapeError, NonFiniteError
            Wrong shape, NaN or inf.
        InertiaError
            If no rigid body has these parameters (``m <= 0``, or ``I_c`` not PSD or
            violating the triangle inequalities), e.g. an estimate that has not converged.
        """
        phi = as_vector("phi", phi, 10)
        m, h, I_O = _unpack(phi)
        if not m > 0.0:
            raise InertiaError("phi", f"has mass {m!r} kg; a payload needs m > 0")
        c = h / m
        return cls(m, c, I_O - m * (float(c @ c) * np.eye(3) - np.outer(c, c)))

    def to_pinocchio(self) -> pin.Inertia:
        """Return the payload as a :class:`pinocchio.Inertia` (spatial, in the link frame)."""
        return pin.Inertia(self.mass, np.array(self.com), np.array(self.inertia))


def add_payload(
    model: Any,
    link: str,
    mass: float,
    com: Any = (0.0, 0.0, 0.0),
    inertia: Any = None,
) -> Any:
    """Return a copy of ``model`` with a rigid payload attached to ``link``.

    The payload's spatial inertia is moved to the frame of the joint body carrying the link
    (with the link's placement when the link hangs on a fixed joint) and added there:
    ``I_j' = I_j + placement.act(I_payload)``. Everything else (other bodies, extra columns,
    gravity) is unchanged. Meant for the simulated "true" plant.

    Parameters
    ----------
    model : RobotModel
        Nominal model (not modified); needs ``pinocchio_model``, ``parameters`` and
        ``with_parameters``.
    link : str
        Link the payload is rigidly attached to.
    mass : float
        Payload mass (kg), ``> 0``.
    com : array_like, shape (3,)
        Payload centre of mass in the link frame (m).
    inertia : array_like, shape (3, 3), optional
        Rotational inertia about the centre of mass, link axes (kg.m^2); default zero
        (point mass).

    Returns
    -------
    RobotModel
        ``model.with_parameters(pi')``, an independent copy.

    Raises
    ------
    UnknownNameError
        Unknown link (the message lists the links).
    InertiaError, ShapeError, NonFiniteError
        Invalid payload (see :class:`Payload`).
    """
    payload = Payload(mass, com, inertia)
    where = link_attachment(model, link)
    block = inertial_parameter_block(model, where.joint_id)
    body = model.pinocchio_model.inertias[where.joint_id]
    loaded = body + payload.to_pinocchio().se3Action(where.placement)
    pi = np.array(model.parameters, dtype=float)
    pi[block] = loaded.toDynamicParameters()
    return model.with_parameters(pi)
