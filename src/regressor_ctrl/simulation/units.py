"""Units at the user-facing edge: which coordinates are lengths, and their display units.

Inside everything is SI (rad, m). Errors are shown in degrees for angular coordinates and
in millimetres for lengths (prismatic joints, Cartesian positions), so that no field
named in degrees ever holds millimetres: :func:`linear_coordinates` says which joint
coordinates are lengths, :func:`display_scale` converts SI errors to display units.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["display_scale", "display_units", "linear_coordinates"]

_PRISMATIC = {
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
    "JointModelTranslation",
}


def linear_coordinates(model: Any) -> np.ndarray:
    """Mask over ``v``, shape ``(nv,)``: True where the coordinate is a length (m).

    Prismatic and translation joints of a model with a ``pinocchio_model`` (a tree, or a
    closed chain whose ``v`` holds its independent joints by name); all False for a model
    without one (e.g. the paper's closed form).
    """
    mask = np.zeros(int(model.nv), dtype=bool)
    pm = getattr(model, "pinocchio_model", None)
    if pm is None:
        return mask
    names = list(model.joint_names)
    for jid in range(1, pm.njoints):
        joint = pm.joints[jid]
        if joint.shortname() not in _PRISMATIC:
            continue
        if pm.nv == model.nv:  # a tree: v is the model's
            mask[joint.idx_v : joint.idx_v + joint.nv] = True
        elif pm.names[jid] in names:  # a closed chain: v holds its independent joints
            mask[names.index(pm.names[jid])] = True
    return mask


def display_units(linear: Any) -> list[str]:
    """``"mm"`` where ``linear`` is True, else ``"deg"`` (one entry per coordinate)."""
    return ["mm" if x else "deg" for x in np.asarray(linear, dtype=bool)]


def display_scale(error: np.ndarray, linear: Any) -> np.ndarray:
    """SI errors (rad, m) in display units (deg, mm), column by column, same shape."""
    e = np.asarray(error, dtype=float)
    return np.where(np.asarray(linear, dtype=bool), 1e3 * e, np.rad2deg(e))
