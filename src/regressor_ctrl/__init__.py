"""regressor_ctrl: Slotine-Li adaptive control of robot manipulators from any URDF.

The public API is re-exported here (see ``__all__``); the subpackages show the layers:

- :mod:`regressor_ctrl.dynamics`: :class:`RobotModel` (any URDF through Pinocchio) and its
  exact Slotine-Li regressor ``Y(q, v, vr, ar) @ pi == H(q) ar + C(q, v) vr + g(q)``;
  payloads (:func:`add_payload`);
- :mod:`regressor_ctrl.parameterization`: what is adapted, ``pi = pi_known + S a``
  (:func:`all_parameters`, :func:`base_parameters`, :func:`payload_parameters`);
- :mod:`regressor_ctrl.closed_chain`: loops declared in the URDF (``<loop_closure>``),
  reduced to independent coordinates (:class:`ClosedChainModel`);
- :mod:`regressor_ctrl.models`: the paper's closed-form MIT arm (:class:`PaperArmModel`);
- :mod:`regressor_ctrl.control`: PD, computed torque, Slotine-Li adaptive (joint and
  Cartesian), adaptation options, sliding-mode term;
- :mod:`regressor_ctrl.trajectories` and :mod:`regressor_ctrl.simulation`: desired
  motions, :func:`simulate` with the real arm's imperfections, :class:`SimulationLog`,
  the :class:`Plant` protocol and the built-in :class:`RK4Plant`;
- :mod:`regressor_ctrl.loop`: the controller-side step for simulation and hardware,
  :class:`ControlLoop` with its safety layer (:class:`SafetyLimits`);
- optional extras, imported lazily: :mod:`regressor_ctrl.viz` (Meshcat),
  :mod:`regressor_ctrl.plotting` (matplotlib), :mod:`regressor_ctrl.case_study` and the
  ``regressor-ctrl`` command line.

Every model satisfies :class:`DynamicsModel`; every deliberate error derives from
:class:`RegressorCtrlError`. SI units and radians throughout.
"""

from __future__ import annotations

from . import exceptions
from .closed_chain import ClosedChainModel, LoopClosure, parse_loop_closures
from .control import (
    AdaptationOptions,
    AdaptiveController,
    CartesianAdaptiveController,
    ComputedTorqueController,
    Controller,
    PDController,
    SlidingModeTerm,
)
from .dynamics import RobotModel
from .dynamics.payload import Payload, add_payload
from .exceptions import RegressorCtrlError
from .loop import ControlLoop, SafetyLimits
from .models.mit_arm import (
    DRAWING_PARAMETERS,
    MIT_ARM_URDF,
    PaperArmModel,
    paper_parameter_map,
    paper_parameters,
    paper_parameters_of,
)
from .parameterization import (
    Parameterization,
    all_parameters,
    base_parameters,
    payload_parameters,
)
from .protocol import DynamicsModel, KinematicModel
from .simulation import Imperfections, Plant, RK4Plant, SimulationLog, simulate
from .trajectories import (
    CartesianCircle,
    CartesianQuintic,
    CartesianSinusoid,
    CartesianTrajectory,
    CartesianWaypoints,
    MultiSegment,
    QuinticTrajectory,
    SinusoidTrajectory,
    TimeScaledTrajectory,
    Trajectory,
)

__version__ = "0.1.0"

__all__ = [
    "DRAWING_PARAMETERS",
    "MIT_ARM_URDF",
    "AdaptationOptions",
    "AdaptiveController",
    "CartesianAdaptiveController",
    "CartesianCircle",
    "CartesianQuintic",
    "CartesianSinusoid",
    "CartesianTrajectory",
    "CartesianWaypoints",
    "ClosedChainModel",
    "ComputedTorqueController",
    "ControlLoop",
    "Controller",
    "DynamicsModel",
    "Imperfections",
    "KinematicModel",
    "LoopClosure",
    "MultiSegment",
    "PDController",
    "PaperArmModel",
    "Parameterization",
    "Payload",
    "Plant",
    "QuinticTrajectory",
    "RK4Plant",
    "RegressorCtrlError",
    "RobotModel",
    "SafetyLimits",
    "SimulationLog",
    "SinusoidTrajectory",
    "SlidingModeTerm",
    "TimeScaledTrajectory",
    "Trajectory",
    "__version__",
    "add_payload",
    "all_parameters",
    "base_parameters",
    "exceptions",
    "paper_parameter_map",
    "paper_parameters",
    "paper_parameters_of",
    "parse_loop_closures",
    "payload_parameters",
    "simulate",
]
