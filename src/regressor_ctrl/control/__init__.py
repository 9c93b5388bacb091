"""Control laws: PD, computed torque, Slotine-Li adaptive (joint and Cartesian).

Every controller follows :class:`regressor_ctrl.control.base.Controller`:
``reset()`` and ``__call__(t, q, v, q_d, v_d, a_d) -> tau``, and works with any model
satisfying :class:`regressor_ctrl.protocol.DynamicsModel`.
"""

from __future__ import annotations

from ..exceptions import SingularJacobianError
from .adaptation import AdaptationLaw, AdaptationOptions, noise_dead_zone
from .adaptive import AdaptiveController
from .base import Controller
from .cartesian import CartesianAdaptiveController
from .computed_torque import ComputedTorqueController
from .gain_design import GainDesign, design_gains, excitation_matrix, rate_limited_gamma
from .pd import PDController
from .reference import (
    reference_acceleration,
    reference_velocity,
    sliding_variable,
    tracking_error,
)
from .robust import SlidingModeTerm

__all__ = [
    "AdaptationLaw",
    "AdaptationOptions",
    "AdaptiveController",
    "CartesianAdaptiveController",
    "ComputedTorqueController",
    "Controller",
    "GainDesign",
    "PDController",
    "SingularJacobianError",
    "SlidingModeTerm",
    "design_gains",
    "excitation_matrix",
    "noise_dead_zone",
    "rate_limited_gamma",
    "reference_acceleration",
    "reference_velocity",
    "sliding_variable",
    "tracking_error",
]
