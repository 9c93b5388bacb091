"""Adapt only an unknown payload rigidly attached to one link.

The robot's own parameters are known (from the file); the payload's 10 inertial
parameters, in the link's frame,

    a = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]      (about the link origin)

are adapted. The payload adds to the parameter block of the joint body that carries the
link: ``pi = pi_known + S a`` with ``S[block] = T`` and zero elsewhere, where ``T`` is the
linear change of frame from the link to that joint's frame
(:func:`~regressor_ctrl.dynamics.payload.inertial_transform_matrix`). ``T = 1`` (a pure
column selection) when the link is the child of a moving joint; a link welded on by fixed
joints (e.g. a tool flange) gets the exact transform of its placement.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..dynamics.inertial import INERTIAL_SUFFIXES
from ..dynamics.payload import (
    inertial_parameter_block,
    inertial_transform_matrix,
    link_attachment,
)
from .parameterization import Parameterization

__all__ = ["payload_parameters"]


def payload_parameters(model: Any, link: str) -> Parameterization:
    """Parameterisation of an unknown rigid payload on ``link``.

    Parameters
    ----------
    model : RobotModel
        Nominal model (without the payload); needs ``pinocchio_model``.
    link : str
        Name of the link carrying the payload.

    Returns
    -------
    Parameterization
        ``kind == "payload"``, ``n_coordinates == 10``, ``pi_known = model.parameters``,
        names ``"payload@<link>.m"``, ``"payload@<link>.mcx"``, ..., ``"payload@<link>.Izz"``.
        ``full_parameters(Payload(...).dynamic_parameters())`` equals
        ``add_payload(model, link, ...).parameters``, and ``coordinates_of`` of the latter
        gives the payload's 10-vector back.

    Raises
    ------
    UnknownNameError
        If ``model`` has no such link (the message lists the links).
    InvalidInputError
        If the link is fixed to the world.
    """
    where = link_attachment(model, link)
    block = inertial_parameter_block(model, where.joint_id)
    p = int(model.n_params)
    T = inertial_transform_matrix(where.placement)
    T_inv = inertial_transform_matrix(where.placement.inverse())
    if np.allclose(T, np.eye(10), rtol=0.0, atol=1e-15):
        T, T_inv = np.eye(10), np.eye(10)
    S = np.zeros((p, 10))
    S[block] = T
    P = np.zeros((10, p))
    P[:, block] = T_inv
    return Parameterization(
        model=model,
        selection=S,
        offset=np.array(model.parameters, dtype=float),
        names=[f"payload@{link}.{n}" for n in INERTIAL_SUFFIXES],
        coordinate_map=P,
        kind="payload",
    )
