"""regressor_ctrl: Slotine-Li adaptive control of robot manipulators from any URDF.

The public API is re-exported here; see ``__all__``.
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
from .simulation import Imperfections, SimulationLog, simulate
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
    "QuinticTrajectory",
    "RegressorCtrlError",
    "RobotModel",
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
