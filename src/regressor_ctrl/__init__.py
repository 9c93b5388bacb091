"""regressor_ctrl: Slotine-Li adaptive control of robot manipulators from any URDF.

The public API is re-exported here (see ``__all__``); the subpackages show the layers:

- :mod:`regressor_ctrl.dynamics`: :class:`RobotModel` (any URDF through Pinocchio) and its
  exact Slotine-Li regressor ``Y(q, v, vr, ar) @ pi == H(q) ar + C(q, v) vr + g(q)``;
  payloads (:func:`add_payload`);
- :mod:`regressor_ctrl.parameterization`: what is adapted, ``pi = pi_known + S a``
  (:func:`all_parameters`, :func:`base_parameters`, :func:`payload_parameters`);
- :mod:`regressor_ctrl.closed_chain`: loops declared in the URDF (``<loop_closure>``),
  reduced to independent coordinates (:class:`ClosedChainModel`);
- :mod:`regressor_ctrl.models.mit_arm`: the paper's MIT arm, a validated special case
  (``PaperArmModel``, ``DRAWING_PARAMETERS``, ``MIT_ARM_URDF``; imported from there);
- :mod:`regressor_ctrl.control`: PD, computed torque, Slotine-Li adaptive (joint and
  Cartesian), adaptation options, sliding-mode term, and their default gains from the
  robot's own numbers (:func:`design_gains`, :func:`rate_limited_gamma`);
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
from .closed_chain import ClosedChainModel
from .control import (
    AdaptationOptions,
    AdaptiveController,
    CartesianAdaptiveController,
    ComputedTorqueController,
    Controller,
    GainDesign,
    PDController,
    SlidingModeTerm,
    design_gains,
    rate_limited_gamma,
)
from .dynamics import RobotModel
from .dynamics.payload import Payload, add_payload
from .exceptions import RegressorCtrlError
from .factory import load_model
from .loop import ControlLoop, SafetyLimits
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
    "GainDesign",
    "Imperfections",
    "KinematicModel",
    "MultiSegment",
    "PDController",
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
    "design_gains",
    "exceptions",
    "load_model",
    "payload_parameters",
    "rate_limited_gamma",
    "simulate",
]


#: Names that used to be re-exported here, and where they live now. The paper's MIT arm
#: is one validated special case, not the generic API: its constants and model live in
#: :mod:`regressor_ctrl.models.mit_arm`; the loop-closure parser in
#: :mod:`regressor_ctrl.closed_chain`.
_MOVED = {
    "DRAWING_PARAMETERS": "regressor_ctrl.models.mit_arm",
    "MIT_ARM_URDF": "regressor_ctrl.models.mit_arm",
    "PaperArmModel": "regressor_ctrl.models.mit_arm",
    "paper_parameter_map": "regressor_ctrl.models.mit_arm",
    "paper_parameters": "regressor_ctrl.models.mit_arm",
    "paper_parameters_of": "regressor_ctrl.models.mit_arm",
    "LoopClosure": "regressor_ctrl.closed_chain",
    "parse_loop_closures": "regressor_ctrl.closed_chain",
}


def __getattr__(name: str) -> object:
    """Resolve a moved name with a :class:`DeprecationWarning` (removed in 0.3)."""
    if name in _MOVED:
        import importlib
        import warnings

        module = _MOVED[name]
        warnings.warn(
            f"regressor_ctrl.{name} moved to {module}.{name}; import it from there "
            "(the top-level alias goes in version 0.3)",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(module), name)
    raise AttributeError(f"module 'regressor_ctrl' has no attribute {name!r}")
