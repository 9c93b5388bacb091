"""The control loop as a thing of its own: one step for simulation and hardware.

- :class:`ControlLoop`: ``tau = loop.step(t, q_meas, v_meas)`` (reference, controller,
  optional safety layer, latency statistics);
- :class:`SafetyLimits` and :class:`Fault`: torque, velocity and position limits (from
  the URDF with :meth:`SafetyLimits.from_model`), a watchdog on stale or non-finite
  measurements, estimates held in bounds, the latched safe stop;
- :class:`TimingStats`: p50/p99/max latency and overruns;
- :mod:`~regressor_ctrl.loop.hooks`: the optional controller and trajectory hooks the loop
  uses, as typed protocols.
"""

from __future__ import annotations

from .control_loop import ControlLoop, TimingStats
from .hooks import (
    CartesianTarget,
    EstimateSettable,
    Estimating,
    HasSlidingVariable,
    ObservingTrajectory,
    Parameterized,
)
from .safety import Fault, SafetyLimits

__all__ = [
    "CartesianTarget",
    "ControlLoop",
    "EstimateSettable",
    "Estimating",
    "Fault",
    "HasSlidingVariable",
    "ObservingTrajectory",
    "Parameterized",
    "SafetyLimits",
    "TimingStats",
]
