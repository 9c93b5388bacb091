"""Inertial parameters of rigid bodies: the 10-vector convention, names, consistency.

Convention (Pinocchio's ``Inertia.toDynamicParameters``): each moving body ``i`` carries

    phi_i = [m, m*cx, m*cy, m*cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]

in SI units (kg, kg.m, kg.m^2), with the centre of mass ``c`` and the rotational inertia
``I`` expressed in the frame of the joint that moves the body, **about the joint frame
origin** (not about the centre of mass). A body is everything rigidly attached to its
joint: links fixed to it in the URDF are merged into it. The model's parameter vector
stacks ``phi_1, ..., phi_N`` in joint order (Pinocchio's joint index 1..N).

A 10-vector is physically consistent iff its 4x4 pseudo-inertia

    J = [[Sigma, h], [h^T, m]],  Sigma = 1/2 tr(I) 1 - I,  h = m c

is positive definite (Wensing, Kim, Slotine, RA-L 2018).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .._validation import as_vector
from ..exceptions import ModelError

__all__ = [
    "INERTIAL_SUFFIXES",
    "N_INERTIAL",
    "body_names",
    "inertial_parameter_names",
    "is_physically_consistent",
    "model_inertial_parameters",
    "pseudo_inertia",
    "set_model_inertial_parameters",
]

#: Number of inertial parameters per body.
N_INERTIAL = 10
#: Suffixes of the per-body parameter names, in the order of the 10-vector.
INERTIAL_SUFFIXES: tuple[str, ...] = (
    "m",
    "mcx",
    "mcy",
    "mcz",
    "Ixx",
    "Ixy",
    "Iyy",
    "Ixz",
    "Iyz",
    "Izz",
)


def body_names(model: pin.Model) -> list[str]:
    """Name of the body moved by each joint 1..N (the URDF child link of the joint).

    The name is that of the first BODY frame attached directly to the joint; a joint
    without one (e.g. a model built by hand) is named after the joint itself.
    """
    names = [model.names[j] for j in range(1, model.njoints)]
    found = [False] * (model.njoints - 1)
    for frame in model.frames:
        j = frame.parentJoint
        if j == 0 or frame.type != pin.FrameType.BODY or found[j - 1]:
            continue
        if frame.placement.isIdentity():
            names[j - 1] = frame.name
            found[j - 1] = True
    for frame in model.frames:  # bodies whose frame is offset from the joint
        j = frame.parentJoint
        if j and frame.type == pin.FrameType.BODY and not found[j - 1]:
            names[j - 1] = frame.name
            found[j - 1] = True
    return names


def inertial_parameter_names(bodies: Sequence[str]) -> list[str]:
    """``["<body>.m", "<body>.mcx", ..., "<body>.Izz", ...]`` for each body in order."""
    return [f"{b}.{s}" for b in bodies for s in INERTIAL_SUFFIXES]


def model_inertial_parameters(model: pin.Model) -> np.ndarray:
    """Stacked 10-vectors of the model's bodies, shape ``(10 * (njoints - 1),)``."""
    if model.njoints <= 1:
        return np.zeros(0)
    return np.concatenate(
        [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
    )


def set_model_inertial_parameters(model: pin.Model, pi: np.ndarray) -> None:
    """Write stacked 10-vectors into ``model.inertias`` (in place).

    Raises
    ------
    ModelError
        If a body's mass is not positive (Pinocchio stores ``c = h / m``).
    """
    n = model.njoints - 1
    pi = as_vector("pi", pi, N_INERTIAL * n)
    for j in range(1, model.njoints):
        phi = pi[N_INERTIAL * (j - 1) : N_INERTIAL * j]
        if not phi[0] > 0.0:
            raise ModelError(
                f"body {j} ({model.names[j]}) would get mass {float(phi[0])!r}; every body "
                "needs a positive mass (Pinocchio stores the centre of mass as h / m)"
            )
        model.inertias[j] = pin.Inertia.FromDynamicParameters(phi.copy())


def pseudo_inertia(phi: np.ndarray) -> np.ndarray:
    """4x4 pseudo-inertia ``J(phi)`` of a 10-vector (see the module docstring)."""
    phi = as_vector("phi", phi, N_INERTIAL)
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = phi
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = (hx, hy, hz)
    J[3, 3] = m
    return J


def is_physically_consistent(phi: np.ndarray, *, tol: float = 0.0) -> bool:
    """Return whether the pseudo-inertia of ``phi`` is positive definite (eig > tol)."""
    return bool(np.linalg.eigvalsh(pseudo_inertia(phi)).min() > tol)
