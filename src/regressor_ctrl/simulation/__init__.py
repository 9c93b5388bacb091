"""Closed-loop simulation with the real arm's imperfections.

- :func:`simulate` -> :class:`SimulationLog`;
- :class:`Imperfections` (saturation, gain error, friction, quantization, noise, delay),
  with the preset :meth:`Imperfections.mit_arm`;
- :class:`Plant`, the protocol of a simulated robot stepped one control period at a time,
  and :class:`RK4Plant`, the built-in one (any model, fixed-step RK4, with its
  :class:`Friction`, or the stick-slip :class:`StickSlipFriction` integrated across its
  switches);
- :func:`rk4_step`, the fixed-step integrator;
- :func:`diagnose`: the saturation and estimate-growth flags of a finished run
  (:mod:`~regressor_ctrl.simulation.diagnostics`; ``simulate`` warns with them);
- :class:`RunLimits` (:mod:`~regressor_ctrl.simulation.limits`): the caps on a run's log
  memory and RK4 steps, checked before it starts;
- ``simulate(..., dynamics="constraint")`` runs a closed-chain plant on Pinocchio's
  constraint dynamics of the closed tree;
- :class:`MujocoPlant` (with :class:`Unmodelled`, :class:`Table`): MuJoCo as the plant
  (optional extra ``mujoco``, imported when a plant is built).
"""

from __future__ import annotations

from .diagnostics import diagnose
from .imperfections import (
    MIT_ARM_ENCODER_RESOLUTION,
    MIT_ARM_STATIC_FRICTION,
    MIT_ARM_STRIBECK_VELOCITY,
    Imperfections,
)
from .integrator import rk4_step
from .limits import RunLimits
from .log import SimulationLog
from .mujoco_plant import MujocoPlant, Table, Unmodelled
from .plant import Friction, Plant, RK4Plant
from .simulator import simulate
from .stiction import StickSlipFriction, StickSlipStepper

__all__ = [
    "MIT_ARM_ENCODER_RESOLUTION",
    "MIT_ARM_STATIC_FRICTION",
    "MIT_ARM_STRIBECK_VELOCITY",
    "Friction",
    "Imperfections",
    "MujocoPlant",
    "Plant",
    "RK4Plant",
    "RunLimits",
    "SimulationLog",
    "StickSlipFriction",
    "StickSlipStepper",
    "Table",
    "Unmodelled",
    "diagnose",
    "rk4_step",
    "simulate",
]
