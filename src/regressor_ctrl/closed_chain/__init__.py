"""Closed kinematic chains: loop closures declared in a URDF and constraint reduction.

- :func:`parse_loop_closures` reads the ``<loop_closure>`` elements of a URDF
  (:mod:`.closure` documents the schema);
- :class:`LoopReduction` solves the closure (Newton, branch-following), the velocity map
  ``G(q)`` and the velocity-product term ``Gdot(v) w`` (:mod:`.reduction`);
- :class:`ClosedChainModel` is the reduced model in the independent coordinates, with the
  same interface as :class:`regressor_ctrl.dynamics.RobotModel` (:mod:`.model`), and
  :class:`ConstraintDynamicsPlant` the same model simulated through Pinocchio's
  ``constraintDynamics``.
"""

from __future__ import annotations

from .closure import LoopClosure, parse_loop_closures
from .model import ClosedChainModel, ConstraintDynamicsPlant
from .reduction import LoopReduction, ReducedKinematics

__all__ = [
    "ClosedChainModel",
    "ConstraintDynamicsPlant",
    "LoopClosure",
    "LoopReduction",
    "ReducedKinematics",
    "parse_loop_closures",
]
