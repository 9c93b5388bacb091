"""Exception hierarchy of regressor_ctrl.

Every error the library raises on purpose derives from :class:`RegressorCtrlError`, so a
caller can catch the whole family with one ``except``. Each subclass carries the offending
values as attributes, and its message says what to change.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "AccelBuildError",
    "AccelUnavailableError",
    "ClosureError",
    "ClosureNotSatisfiableError",
    "ConfigurationOutOfRangeError",
    "CoordinateMapError",
    "DtypeError",
    "EstimateGrowthWarning",
    "GainError",
    "InertiaError",
    "InvalidInputError",
    "JointMappingError",
    "LogFileError",
    "MimicJointError",
    "MissingDependencyError",
    "MissingInertiaWarning",
    "MissingMeshWarning",
    "MjcfError",
    "ModelError",
    "MujocoCompileError",
    "NativeMessageWarning",
    "NonFiniteError",
    "PhysicalConsistencyError",
    "PhysicalConsistencyWarning",
    "PlaceholderInertiaWarning",
    "RegressorCtrlError",
    "RegressorCtrlWarning",
    "RobotNameWarning",
    "RunTooLargeError",
    "SaturationWarning",
    "ShapeError",
    "SimulationDivergedError",
    "SingularJacobianError",
    "SingularMassMatrixError",
    "SweepError",
    "SweepSpecError",
    "UnderdeterminedClosureError",
    "UnknownNameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "UrdfError",
]


class RegressorCtrlError(Exception):
    """Base class of every error raised on purpose by regressor_ctrl."""


class RegressorCtrlWarning(UserWarning):
    """Base class of every warning regressor_ctrl issues (``warnings.warn``)."""


# --- message helpers --------------------------------------------------------------------
#: Longest list of names or values a message spells out before it says "... (N in all)".
MAX_LISTED = 8


def format_names(names: Sequence[Any], limit: int = MAX_LISTED) -> str:
    """Return ``"a, b, c"``, or the first ``limit`` names then ``"... (N in all)"``."""
    items = [str(n) for n in names]
    if len(items) <= limit:
        return ", ".join(items)
    return ", ".join(items[:limit]) + f", ... ({len(items)} in all)"


def format_value(value: Any, limit: int = MAX_LISTED) -> str:
    """Return a value for a one-line message.

    A scalar as ``%.4g``, a small array on one line, a large one as ``"array of shape
    (7, 7)"`` (the full value stays on the exception).
    """
    try:
        arr = np.asarray(value)
    except Exception:  # pragma: no cover - anything numpy cannot read
        return repr(value)[:60]
    if arr.dtype.kind not in "biufc":
        text = " ".join(repr(value).split())
        return text if len(text) <= 60 else text[:57] + "..."
    if arr.ndim == 0:
        return f"{arr.item():.4g}" if arr.dtype.kind in "fc" else str(arr.item())
    if arr.size <= limit:
        with np.printoptions(precision=4, suppress=False, floatmode="maxprec"):
            return " ".join(np.array2string(arr, separator=", ").split())
    return f"array of shape {arr.shape}"


# --- input validation -----------------------------------------------------------------
class InvalidInputError(RegressorCtrlError, ValueError):
    """An argument has a wrong value (base of the input errors)."""


class ShapeError(InvalidInputError):
    """An array has the wrong shape or dtype.

    Attributes
    ----------
    name : str
        Name of the argument.
    expected : tuple
        Expected shape.
    got : tuple
        Shape received.
    """

    def __init__(self, name: str, expected: Sequence[Any], got: Sequence[Any], hint: str = ""):
        self.name, self.expected, self.got = name, tuple(expected), tuple(got)
        msg = f"{name} must have shape {self.expected}, got {self.got}"
        super().__init__(msg + (f"; {hint}" if hint else ""))


class DtypeError(ShapeError):
    """An array has a non-real dtype (bool, complex, string, object).

    Attributes
    ----------
    name : str
        Name of the argument.
    dtype : str
        The dtype received.
    """

    def __init__(self, name: str, dtype: Any, expected: Sequence[Any] = ()):
        self.dtype = str(dtype)
        InvalidInputError.__init__(
            self,
            f"{name} must be a real-valued (float or integer) array, got dtype {self.dtype}; "
            "convert it with numpy.asarray(x, dtype=float)",
        )
        self.name, self.expected, self.got = name, tuple(expected), ()


class NonFiniteError(InvalidInputError):
    """An array holds NaN or infinity (e.g. a corrupted measurement).

    Attributes
    ----------
    name : str
        Name of the argument.
    indices : list[int]
        Flat indices of the non-finite entries (all of them; the message lists at most
        :data:`MAX_LISTED`).
    """

    def __init__(self, name: str, indices: Sequence[int], *, message: str = ""):
        self.name, self.indices = name, list(indices)
        super().__init__(
            message
            or f"{name} contains NaN or inf at index [{format_names(self.indices)}]; "
            "check the sensor or the upstream computation"
        )


class GainError(InvalidInputError):
    """A gain is not symmetric positive definite (or not positive where it must be).

    The message is one line: the gain, what is wrong, the joints (or parameters)
    concerned and the value that fails; the whole gain stays in :attr:`value`.

    Attributes
    ----------
    name : str
        Name of the gain.
    value : numpy.ndarray or float
        The offending gain (the full array).
    concerned : list[str]
        The joints (or parameters, or indices) where it fails.
    """

    def __init__(self, name: str, value: Any, reason: str, *, concerned: Sequence[str] = ()):
        self.name, self.value, self.concerned = name, value, [str(c) for c in concerned]
        where = f" at {format_names(self.concerned)}" if self.concerned else ""
        try:
            wide = np.ndim(value) >= 2
        except (TypeError, ValueError):  # a ragged list
            wide = False
        shown = "" if wide else f"; got {format_value(value)}"
        super().__init__(" ".join(f"gain {name} {reason}{where}{shown}".split()))


class CoordinateMapError(InvalidInputError):
    """``coordinates_of`` cannot give the true coordinates without a ``coordinate_map``.

    Raised when ``pi - pi_known`` is not in the range of ``S`` and the parameterisation
    has no explicit ``coordinate_map``: ``pinv(S) (pi - pi_known)`` would then be a
    least-squares fit, not the true ``a``.

    Attributes
    ----------
    residual : numpy.ndarray, shape (p,)
        ``(pi - pi_known) - S pinv(S) (pi - pi_known)``.
    parameters : list[str]
        Names of the model parameters with the largest residual (the message's).
    """

    def __init__(self, residual: Any, parameters: Sequence[str], tolerance: float):
        self.residual = np.asarray(residual)
        self.parameters = list(parameters)
        worst = float(np.abs(self.residual).max(initial=0.0))
        super().__init__(
            f"pi - pi_known is not in the range of S (residual {worst:.3g} on "
            f"{format_names(self.parameters, 4)}, above the tolerance {tolerance:.3g}), so "
            "pinv(S) would not give the true coordinates: pass coordinate_map=P with P S = "
            "I and Y S P d = Y d for every d, e.g. "
            "regressor_ctrl.parameterization.coordinate_map_from_base(model, S)"
        )


class InertiaError(InvalidInputError):
    """Inertial parameters that no rigid body can have (mass <= 0, inertia not PSD, ...).

    Attributes
    ----------
    name : str
        Name of the argument.
    """

    def __init__(self, name: str, reason: str):
        self.name = name
        super().__init__(f"{name} {reason}")


class UnknownNameError(InvalidInputError, KeyError):
    """A link, joint or frame name is not in the model.

    Attributes
    ----------
    kind : str
        "link", "joint", "frame", ...
    name : str
        The unknown name.
    available : list[str]
        The names that exist.
    """

    def __init__(self, kind: str, name: str, available: Sequence[str]):
        self.kind, self.name, self.available = kind, name, list(available)
        shown = ", ".join(self.available[:30]) + (" ..." if len(self.available) > 30 else "")
        super().__init__(f"unknown {kind} {name!r}; available {kind}s: {shown}")

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class UnknownRobotError(UnknownNameError):
    """A robot name is not known to example-robot-data."""

    def __init__(self, name: str, available: Sequence[str]):
        super().__init__("robot", name, available)


# --- models ---------------------------------------------------------------------------
class ModelError(RegressorCtrlError):
    """A robot model cannot be built or used as asked."""


class PhysicalConsistencyError(InertiaError, ModelError):
    """Inertial data or joint axes no physical robot has (:mod:`.dynamics.consistency`).

    Raised at load (``RobotModel.from_urdf``, ``from_example_robot_data``, ``from_mjcf``,
    ``from_pinocchio``, :func:`regressor_ctrl.load_model`, ``ClosedChainModel.from_urdf``)
    and by ``with_parameters``; ``check_physics=False`` (command line:
    ``--no-physics-check``) skips the check. Both an :class:`InertiaError` (an input
    error) and a :class:`ModelError` (the model cannot be built as asked).

    Attributes
    ----------
    source : str
        The file, robot name or ``"parameters"``.
    violations : tuple
        Every violation found (each names the link or body, the condition and the
        numbers; the message lists at most :data:`MAX_LISTED`).
    """

    def __init__(self, source: str, violations: Sequence[Any]):
        self.source, self.violations = source, tuple(violations)
        listed = "; ".join(str(v) for v in self.violations[:MAX_LISTED])
        if len(self.violations) > MAX_LISTED:
            listed += f"; ... ({len(self.violations)} in all)"
        InertiaError.__init__(
            self,
            f"{source}:",
            f"physically impossible model ({listed}); fix the values, or pass "
            "check_physics=False (command line: --no-physics-check) to use it anyway",
        )


class PhysicalConsistencyWarning(RegressorCtrlWarning):
    """Inertial data consistent only within the tolerance (the model is used).

    Also a link's impossible inertia absorbed by the body it is welded into; the message
    says where.

    Attributes
    ----------
    source : str
        The file, robot name or ``"parameters"``.
    violations : tuple
        The borderline findings.
    """

    def __init__(self, source: str, violations: Sequence[Any]):
        self.source, self.violations = source, tuple(violations)
        listed = "; ".join(str(v) for v in self.violations[:MAX_LISTED])
        if len(self.violations) > MAX_LISTED:
            listed += f"; ... ({len(self.violations)} in all)"
        super().__init__(f"{source}: {listed}")


class SingularJacobianError(ModelError):
    """The frame Jacobian lost rank: the Cartesian reference is not defined there.

    Attributes
    ----------
    q : numpy.ndarray
        Configuration (rad) where it happened.
    frame : str
        The controlled frame.
    cond : float
        Condition number of the Jacobian there (inf if it is rank-deficient).
    """

    def __init__(self, q: Any, frame: str, cond: float):
        self.q, self.frame, self.cond = q, frame, cond
        super().__init__(
            f"the Jacobian of frame {frame!r} is singular at q = {[float(x) for x in q]} "
            f"(condition number of J {cond:.3g}); keep the Cartesian trajectory away "
            "from singular configurations"
        )


class UrdfError(ModelError):
    """A URDF file is missing or malformed.

    Attributes
    ----------
    source : str
        Path or a short excerpt of the XML string.
    """

    def __init__(self, source: str, reason: str):
        self.source = source
        super().__init__(f"cannot load URDF {source!r}: {reason}")


class SingularMassMatrixError(ModelError):
    """A model's mass matrix is singular: it cannot be simulated or scale the gains.

    Attributes
    ----------
    bodies : list[str]
        The moving bodies without mass or inertial data (may be empty when the
        singularity has another cause).
    joints : list[str]
        The joints along the mass matrix's null directions.
    """

    def __init__(self, what: str, bodies: Sequence[str], joints: Sequence[str], fix: str):
        self.bodies, self.joints = list(bodies), list(joints)
        if self.bodies:
            cause = f"bodies without mass or inertial data: {format_names(self.bodies)}"
        else:
            cause = f"no inertia along joint(s) {format_names(self.joints)}"
        super().__init__(f"{what}: its mass matrix is singular ({cause}); {fix}")


class MissingInertiaWarning(RegressorCtrlWarning):
    """A URDF's moving bodies have no mass (no ``<inertial>``, or a zero mass).

    Attributes
    ----------
    bodies : list[str]
        The moving bodies without mass.
    source : str
        The URDF file or robot name.
    """

    def __init__(self, source: str, bodies: Sequence[str]):
        self.source, self.bodies = source, list(bodies)
        n = len(self.bodies)
        super().__init__(
            f"{source}: {n} moving {'body has' if n == 1 else 'bodies have'} "
            f"no mass (no <inertial>): {format_names(self.bodies)}; as a plant its mass "
            "matrix may be singular (simulate refuses it), as a controller's structure it "
            "still serves (adapt all or base parameters from a_hat = 0)"
        )


class PlaceholderInertiaWarning(RegressorCtrlWarning):
    """A URDF's links carry the unit inertia tensor, a placeholder rather than data.

    ``ixx = iyy = izz = 1 kg.m^2`` with zero products: what description packages write
    when the CAD inertia is not known (ROS-Industrial support packages, e.g. Kawasaki's).
    The model uses the values as written, for the controller and the plant alike.

    Attributes
    ----------
    links : list[str]
        The links with the unit tensor.
    source : str
        The URDF file or robot name.
    """

    def __init__(self, source: str, links: Sequence[str]):
        self.source, self.links = source, list(links)
        n = len(self.links)
        super().__init__(
            f"{source}: {n} {'link has' if n == 1 else 'links have'} the unit inertia "
            f"tensor (ixx = iyy = izz = 1 kg.m^2, a common placeholder): "
            f"{format_names(self.links)}; the dynamics use it as written, so a run's "
            "numbers are not the real robot's (give those links their inertia data)"
        )


class NativeMessageWarning(RegressorCtrlWarning):
    """A C++ library printed messages about a file it accepted (captured, not lost).

    urdfdom, Pinocchio's MJCF parser, coal's mesh loader and MuJoCo write their
    diagnostics to the process's stdout/stderr; the loaders capture them
    (:mod:`regressor_ctrl._native`) and report them in one warning, e.g. a ``<visual>``
    urdfdom could not parse (its shapes are then not drawn), or a texture Pinocchio skips.

    Attributes
    ----------
    source : str
        The file or robot name.
    library : str
        Which library spoke (``"urdfdom"``, ``"Pinocchio's MJCF parser"``, ...).
    messages : tuple of str
        What it said, one message per entry (source locations dropped).
    """

    def __init__(self, source: str, library: str, messages: Sequence[str], effect: str = ""):
        self.source, self.library, self.messages = source, library, tuple(messages)
        listed = "; ".join(self.messages[:MAX_LISTED])
        if len(self.messages) > MAX_LISTED:
            listed += f"; ... ({len(self.messages)} in all)"
        super().__init__(
            f"{source}: {library} says: {listed}" + (f"; {effect}" if effect else "")
        )


class RobotNameWarning(RegressorCtrlWarning):
    """A robot loaded by name says it is another robot (its file or URDF robot name).

    Attributes
    ----------
    requested : str
        The name asked for.
    path : str
        The URDF file actually loaded.
    robot_name : str
        The ``<robot name=...>`` of that file.
    """

    def __init__(self, requested: str, path: str, robot_name: str, conflict: str):
        self.requested, self.path, self.robot_name = requested, path, robot_name
        super().__init__(
            f"robot name {requested!r} loaded {path} (URDF robot {robot_name!r}; "
            f"{conflict}): the model is that file's robot, not the one named"
        )


class UnsupportedJointError(ModelError):
    """A joint type is not supported by the requested operation.

    Attributes
    ----------
    joint : str
        Joint name.
    joint_type : str
        Pinocchio short name of its type.
    """

    def __init__(self, joint: str, joint_type: str, hint: str):
        self.joint, self.joint_type = joint, joint_type
        super().__init__(f"joint {joint!r} of type {joint_type} is not supported: {hint}")


class MjcfError(ModelError):
    """An MJCF file is missing, malformed, or not a robot the controller's model can be.

    Attributes
    ----------
    source : str
        The path.
    """

    def __init__(self, source: str, reason: str):
        self.source = source
        super().__init__(f"cannot load MJCF {source!r}: {reason}")


class MujocoCompileError(ModelError):
    """MuJoCo cannot compile a robot description (URDF or MJCF) into a plant.

    Attributes
    ----------
    source : str
        The path, or ``"<URDF string>"``.
    reason : str
        MuJoCo's own message.
    """

    def __init__(self, source: str, reason: str):
        self.source, self.reason = source, reason
        super().__init__(
            f"MuJoCo cannot compile {source!r}: {reason}; fix the file (MuJoCo needs a "
            "positive mass and inertia on every moving link, inertias obeying the "
            "triangle inequality) or pass an MJCF that MuJoCo accepts"
        )


class JointMappingError(ModelError):
    """The joints of a MuJoCo model and of the controller's model do not match by name.

    Attributes
    ----------
    missing : list[str]
        The controller's joints that the MuJoCo model lacks.
    extra : list[str]
        MuJoCo joints that the controller does not have.
    """

    def __init__(self, source: str, missing: Sequence[str], extra: Sequence[str]):
        self.missing, self.extra = list(missing), list(extra)
        parts = []
        if self.missing:
            parts.append(f"controller joints missing in MuJoCo: {self.missing}")
        if self.extra:
            parts.append(f"MuJoCo joints unknown to the controller: {self.extra}")
        super().__init__(
            f"joints of {source!r} do not match the controller's by name ("
            + "; ".join(parts)
            + "); rename them, or lock the extra ones (locked_joints=[...])"
        )


class MissingDependencyError(RegressorCtrlError, ImportError):
    """An optional package is not installed.

    Attributes
    ----------
    package : str
        The missing package.
    extra : str
        The ``regressor_ctrl`` extra that installs it.
    """

    def __init__(self, package: str, extra: str, feature: str):
        self.package, self.extra = package, extra
        super().__init__(
            f"{feature} needs the {package!r} package: pip install 'regressor_ctrl[{extra}]'"
        )


class AccelBuildError(RegressorCtrlError):
    """The optional compiled kernel (:mod:`regressor_ctrl.accel`) cannot be built.

    Attributes
    ----------
    step : str
        What is missing or failed: ``"compiler"``, ``"python-headers"``,
        ``"pinocchio-headers"``, ``"eigen-headers"``, ``"libraries"`` or ``"compile"``.
    """

    def __init__(self, step: str, message: str):
        self.step = step
        super().__init__(f"cannot build the compiled regressor kernel ({step}): {message}")


class AccelUnavailableError(RegressorCtrlError):
    """``REGRESSOR_CTRL_ACCEL=require`` but the compiled kernel cannot be loaded.

    Attributes
    ----------
    reason : str
        Why it is not available (not built for this Pinocchio/NumPy, or a load error).
    """

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(
            f"REGRESSOR_CTRL_ACCEL=require, but the compiled kernel is not available: "
            f"{reason}; build it with `python -m regressor_ctrl.accel build`"
        )


class MimicJointError(ModelError):
    """Mimic joints (``q_f = m q_l + o``) used in a way the coupling forbids.

    E.g. a follower locked while its leader moves. The message lists every follower
    concerned at once.

    Attributes
    ----------
    followers : tuple of str
        The followers concerned.
    leaders : tuple of str
        Their (ultimate) leaders, sorted; locking these locks their followers too.
    """

    def __init__(self, followers: Sequence[str], leaders: Sequence[str], reason: str):
        self.followers, self.leaders = tuple(followers), tuple(leaders)
        super().__init__(reason)


# --- closed kinematic chains ------------------------------------------------------------
class ClosureError(ModelError):
    """A loop closure is declared wrongly or cannot be used."""


class ClosureNotSatisfiableError(ClosureError):
    """Newton iteration on the closure equations did not converge.

    Attributes
    ----------
    residual : float
        Norm of the closure residual at the last iterate (m).
    """

    def __init__(self, residual: float, reason: str):
        self.residual = residual
        super().__init__(
            f"loop closure cannot be satisfied ({reason}); residual {residual:.3e} m"
        )


class ConfigurationOutOfRangeError(ClosureError, InvalidInputError):
    """A configuration is outside the range the linkage can reach.

    Attributes
    ----------
    q : numpy.ndarray
        The offending configuration.
    """

    def __init__(self, q: Any, reason: str):
        self.q = q
        super().__init__(
            " ".join(
                f"configuration {format_value(q)} is outside the linkage's range: "
                f"{reason}".split()
            )
        )


class UnderdeterminedClosureError(ClosureError):
    """The declared independent joints do not determine the loop."""


# --- simulation -----------------------------------------------------------------------
class SimulationDivergedError(RegressorCtrlError):
    """A fault stopped a simulation: non-finite numbers, a speed bound, failed dynamics.

    Every fault inside :func:`regressor_ctrl.simulation.simulate`'s loop ends as this
    error (a non-finite measurement, controller torque or estimate, a failure or a
    non-finite result of the plant's dynamics, an overflow inside an RK4 step, a speed
    above ``max_velocity``); the original exception, if any, is its ``__cause__``.

    Attributes
    ----------
    time : float
        Simulated time (s) at which the fault was detected.
    joints : list[int]
        Indices of the joints concerned (every joint when the fault cannot be narrowed
        down, e.g. a singular mass matrix; empty for a non-finite estimate).
    cause : str
        Where the fault arose: ``"measurement"`` (the sensor model returned NaN or inf),
        ``"controller"`` (a non-finite torque or estimate, or the control step failed on
        a non-finite value), ``"plant"`` (the plant's dynamics failed or produced a
        non-finite state: NaN, an overflow inside an integration step) or ``"speed"``
        (a speed above the divergence bound).
    reason : str
        What happened, in words (the end of the message).
    log : SimulationLog or None
        The finite log of the control instants recorded before the fault (None if it
        happened at the first one, or when the error was raised outside ``simulate``).
    """

    #: The values :attr:`cause` takes.
    CAUSES = ("measurement", "controller", "plant", "speed")

    def __init__(
        self, time: float, joints: Sequence[int], reason: str, *, cause: str = "plant"
    ):
        self.time, self.joints = float(time), [int(j) for j in joints]
        self.reason, self.cause = reason, cause
        self.log: Any = None
        where = f" on joint(s) {self.joints}" if self.joints else ""
        super().__init__(f"simulation diverged at t = {self.time:.4f} s{where}: {reason}")

    def __reduce__(self) -> Any:  # picklable (process pools) with its attributes
        return (
            type(self),
            (self.time, self.joints, self.reason),
            {"cause": self.cause, "log": self.log},
        )


class RunTooLargeError(InvalidInputError):
    """A simulation would allocate or integrate far more than intended (refused up front).

    See :mod:`regressor_ctrl.simulation.limits` (the caps and how to raise them).

    Attributes
    ----------
    estimate : float
        What the run would take (bytes of log, or RK4 steps).
    limit : float
        The cap it exceeds (same unit).
    option : str or None
        The :class:`~regressor_ctrl.simulation.limits.RunLimits` field that raises the cap
        (``"max_log_bytes"``, ``"max_plant_steps"``); ``None`` for a cap that cannot be
        raised (the RK4 steps in one control period).
    """

    def __init__(
        self, message: str, *, estimate: float, limit: float, option: str | None = None
    ):
        self.estimate, self.limit = float(estimate), float(limit)
        self.option = option
        super().__init__(message)


class LogFileError(InvalidInputError, OSError):
    """A :class:`~regressor_ctrl.simulation.SimulationLog` file cannot be written or read.

    Missing, not a saved log (another ``.npz``, a text file, a corrupted header), or a log
    holding what cannot be saved (object arrays). Also an ``OSError`` (and, as a bad
    argument, an :class:`InvalidInputError`).

    Attributes
    ----------
    path : str
        The file.
    """

    def __init__(self, path: str, reason: str):
        self.path = path
        super().__init__(f"SimulationLog file {path!r}: {reason}")

    def __str__(self) -> str:  # OSError would format its own (errno, strerror) pair
        return str(self.args[0])


# --- sweeps -----------------------------------------------------------------------------
class SweepSpecError(InvalidInputError):
    """A sweep description (TOML file or dictionary) has a bad or unknown key.

    Attributes
    ----------
    key : str
        Dotted path of the offending key, e.g. ``"controllers[1].gamma"``.
    reason : str
        What is wrong and what to write instead.
    """

    def __init__(self, key: str, reason: str):
        self.key, self.reason = key, reason
        super().__init__(f"sweep spec: {key}: {reason}")


class SweepError(RegressorCtrlError):
    """A sweep cannot run or continue (output folder, resume mismatch, workers lost)."""


# --- warnings ---------------------------------------------------------------------------
class MissingMeshWarning(RegressorCtrlError, UserWarning):  # noqa: N818 (a warning)
    """The viewer could not find some mesh files of a URDF (the message names them).

    A warning (``warnings.warn``), and a :class:`RegressorCtrlError` like everything the
    package raises or warns on purpose (so ``-W error`` turns it into one).
    """


class SaturationWarning(RegressorCtrlWarning):
    """A run spent more than a set share of its samples at the torque limit.

    Attributes
    ----------
    share : float
        Share of the samples with at least one joint at its limit (0..1).
    joints : list[int]
        The joints that were clipped.
    """

    def __init__(self, message: str, share: float, joints: Sequence[int]):
        self.share, self.joints = float(share), list(joints)
        super().__init__(message)


class EstimateGrowthWarning(RegressorCtrlWarning):
    """The parameter estimates grew beyond a bound relative to their scale.

    Attributes
    ----------
    growth : float
        Largest ``max_i |a_hat_i(t)| / scale`` of the run.
    time : float
        When it first exceeded the bound (s).
    """

    def __init__(self, message: str, growth: float, time: float):
        self.growth, self.time = float(growth), float(time)
        super().__init__(message)
