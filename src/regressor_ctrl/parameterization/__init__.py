"""Parameterisations for adaptation: ``pi = pi_known + S a`` with their own regressor ``Y S``.

- :func:`all_parameters`: every parameter of the model;
- :func:`base_parameters`: the identifiable combinations, computed numerically;
- :func:`payload_parameters`: the 10 inertial parameters of a payload on a named link.
"""

from __future__ import annotations

from .all import all_parameters
from .base import BaseParameterization, base_parameters, coordinate_map_from_base
from .parameterization import Parameterization
from .payload import payload_parameters

__all__ = [
    "BaseParameterization",
    "Parameterization",
    "all_parameters",
    "base_parameters",
    "coordinate_map_from_base",
    "payload_parameters",
]
