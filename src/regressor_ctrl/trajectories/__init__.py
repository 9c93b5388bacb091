"""Desired trajectories: ``trajectory(t) -> (q_d, v_d, a_d)``.

- :class:`Trajectory` (protocol) and :func:`sample`;
- :class:`QuinticTrajectory`: the paper's fifth-order point-to-point motion, then hold;
- :class:`MultiSegment`: segments in sequence, e.g. through waypoints;
- :class:`SinusoidTrajectory`: sums of sinusoids for persistent excitation;
- Cartesian versions: :class:`CartesianTrajectory`, :class:`CartesianQuintic`,
  :class:`CartesianWaypoints`, :class:`CartesianSinusoid`, :class:`CartesianCircle`;
- :class:`TimeScaledTrajectory`: slows down when the commanded torque nears saturation.
"""

from __future__ import annotations

from .base import Trajectory, TrajectoryBase, sample
from .cartesian import (
    CartesianCircle,
    CartesianQuintic,
    CartesianSinusoid,
    CartesianTrajectory,
    CartesianWaypoints,
    is_cartesian,
)
from .quintic import QuinticTrajectory, quintic_coefficients
from .segments import MultiSegment
from .sinusoids import SinusoidTrajectory
from .time_scaling import TimeScaledTrajectory

__all__ = [
    "CartesianCircle",
    "CartesianQuintic",
    "CartesianSinusoid",
    "CartesianTrajectory",
    "CartesianWaypoints",
    "MultiSegment",
    "QuinticTrajectory",
    "SinusoidTrajectory",
    "TimeScaledTrajectory",
    "Trajectory",
    "TrajectoryBase",
    "is_cartesian",
    "quintic_coefficients",
    "sample",
]
