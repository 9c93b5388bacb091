"""Robot models from URDF and their exact Slotine-Li regressor.

Public names: :class:`RobotModel` (the model), the loaders of :mod:`.loading`, the
10-vector helpers of :mod:`.inertial`, the regressor evaluator of :mod:`.slotine_li` and
the extra-column conventions of :mod:`.extra_terms`, and the payload helpers of
:mod:`.payload`.
"""

from __future__ import annotations

from .extra_terms import COULOMB_EPS, EXTRA_COLUMN_KINDS, coulomb_phi
from .inertial import (
    INERTIAL_SUFFIXES,
    is_physically_consistent,
    model_inertial_parameters,
    project_physically_consistent,
    pseudo_inertia,
)
from .loading import DEFAULT_LOCKED_JOINTS, example_robot_names, load_urdf, lock_joints
from .payload import Payload, add_payload
from .robot_model import RobotModel
from .slotine_li import SlotineLiRegressor, fast_path_applies

__all__ = [
    "COULOMB_EPS",
    "DEFAULT_LOCKED_JOINTS",
    "EXTRA_COLUMN_KINDS",
    "INERTIAL_SUFFIXES",
    "Payload",
    "RobotModel",
    "SlotineLiRegressor",
    "add_payload",
    "coulomb_phi",
    "example_robot_names",
    "fast_path_applies",
    "is_physically_consistent",
    "load_urdf",
    "lock_joints",
    "model_inertial_parameters",
    "project_physically_consistent",
    "pseudo_inertia",
]
