r"""The safety layer of a control loop: limits, a watchdog and the safe stop.

At each step of a :class:`~regressor_ctrl.loop.ControlLoop` with a :class:`SafetyLimits`:

1. **watchdog on the measurement**: a non-finite ``q`` or ``v``, a measurement older than
   ``max_age`` (its ``stamp`` given to ``step``), or the same ``(q, v)`` repeated bit for
   bit for more than ``stale_steps`` steps (a frozen driver) is a fault;
2. **state limits**: ``q`` outside ``[position_lower, position_upper]`` or ``|v|`` above
   ``velocity_limit`` is a fault;
3. the controller runs; a torque that is not finite (or that it fails to compute, e.g. at
   a singular configuration) is a fault;
4. **estimates held in bounds**: an estimate ``a_hat`` outside ``estimate_bounds`` is
   clipped back into them (through the controller's ``set_a_hat``; a controller without
   it faults instead);
5. **torque limit**: the command is clipped to ``|tau_i| <= torque_limit_i`` (counted,
   not a fault).

A fault latches the loop into the **safe stop** until ``reset()``: from then on every step
returns

.. math::  \tau_{stop} = \mathrm{clip}\big(g(q_{ok}) - D\,v_{ok},\ \pm\tau_{max}\big)

with ``g`` the gravity torque of ``stop_model`` (none if it is ``None``), ``D =
stop_damping`` (N.m.s/rad) and ``(q_ok, v_ok)`` the current measurement where it is
finite (else the last finite one, and ``v_ok = 0``): the arm is braked by damping while
gravity is held, the "controlled stop" (stop category 1) of a manipulator.

:meth:`SafetyLimits.from_model` takes the limits from the URDF (Pinocchio's
``effortLimit``, ``velocityLimit``, position limits; a zero effort or velocity limit and
an unbounded position mean "no limit") and derives the braking damping from the robot's
own inertia: ``D_i = H_ii(q_0) / stop_time`` with ``stop_time = 0.05 s`` by default, so that
a joint moving alone decelerates with time constant ``stop_time``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import (
    MAX_JOINTS,
    as_box,
    as_broadcast,
    as_int,
    as_scalar,
    as_vector,
    bounded_limits,
    check_model,
)
from ..exceptions import InvalidInputError, ShapeError

__all__ = ["Fault", "SafetyLimits"]

_PER_JOINT = "give a scalar or one per joint"


def _limits(name: str, value: Any, nv: int, *, positive: bool) -> np.ndarray | None:
    if value is None:
        return None
    return as_broadcast(f"SafetyLimits.{name}", value, nv, positive=positive, finite=False,
                        note="inf for no limit", hint=_PER_JOINT)  # fmt: skip


@dataclass(frozen=True)
class Fault:
    """Why a loop went into its safe stop.

    Attributes
    ----------
    time : float
        Loop time ``t`` of the step that faulted (s).
    kind : str
        ``"non_finite_measurement"``, ``"stale_measurement"``, ``"position_limit"``,
        ``"velocity_limit"``, ``"controller"`` or ``"estimate_bounds"``.
    joints : list of int
        The joints (or estimate entries) concerned (may be empty).
    message : str
        One line saying what happened.
    """

    time: float
    kind: str
    joints: list[int]
    message: str


@dataclass(frozen=True, eq=False)
class SafetyLimits:
    """Limits and watchdog settings of a :class:`~regressor_ctrl.loop.ControlLoop`.

    Every field is optional (``None``: not checked); scalars apply to every joint. SI.

    Parameters
    ----------
    nv : int
        Number of joints.
    torque_limit : float or array_like (nv,), optional
        ``|tau_i| <= torque_limit_i`` (N.m); the command is clipped.
    velocity_limit : float or array_like (nv,), optional
        ``|v_i| <= velocity_limit_i`` (rad/s) or a fault.
    position_lower, position_upper : float or array_like (nv,), optional
        ``position_lower <= q <= position_upper`` (rad) or a fault.
    max_age : float, optional
        Largest age ``t - stamp`` of a measurement (s) before it is stale.
    stale_steps : int, optional
        Largest number of consecutive steps with a bit-identical ``(q, v)`` (a driver
        that stopped updating). Off by default: a perfect simulated sensor at rest repeats.
    estimate_bounds : (array_like (m,), array_like (m,)), optional
        Box ``lower <= a_hat <= upper`` the estimate is held in.
    stop_damping : float or array_like (nv,)
        Braking damping ``D`` of the safe stop (N.m.s/rad), ``>= 0``; default 0.
    stop_model : DynamicsModel, optional
        Its ``gravity(q)`` is held during the safe stop; default none.
    """

    nv: int
    torque_limit: Any = None
    velocity_limit: Any = None
    position_lower: Any = None
    position_upper: Any = None
    max_age: float | None = None
    stale_steps: int | None = None
    estimate_bounds: tuple[Any, Any] | None = None
    stop_damping: Any = 0.0
    stop_model: Any = None
    _arrays: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        nv = as_int("SafetyLimits.nv", self.nv, minimum=1, maximum=MAX_JOINTS)
        arrays = self._arrays
        arrays["torque_limit"] = _limits("torque_limit", self.torque_limit, nv, positive=True)
        arrays["velocity_limit"] = _limits(
            "velocity_limit", self.velocity_limit, nv, positive=True
        )
        arrays["position_lower"] = _limits("position_lower", self.position_lower, nv,
                                           positive=False)  # fmt: skip
        arrays["position_upper"] = _limits("position_upper", self.position_upper, nv,
                                           positive=False)  # fmt: skip
        lo, hi = arrays["position_lower"], arrays["position_upper"]
        if lo is not None and hi is not None and np.any(lo > hi):
            raise InvalidInputError("SafetyLimits: position_lower > position_upper")
        if self.stop_damping is None:
            raise InvalidInputError("SafetyLimits.stop_damping must be given (0 for none)")
        arrays["stop_damping"] = as_broadcast("SafetyLimits.stop_damping", self.stop_damping,
                                              nv, non_negative=True, note="N.m.s/rad",
                                              hint=_PER_JOINT)  # fmt: skip
        if self.max_age is not None:
            as_scalar("SafetyLimits.max_age", self.max_age, positive=True, unit="s")
        if self.stale_steps is not None:
            as_int("SafetyLimits.stale_steps", self.stale_steps, minimum=1)
        arrays["estimate_bounds"] = (
            None
            if self.estimate_bounds is None
            else as_box("SafetyLimits.estimate_bounds", self.estimate_bounds, None)
        )
        if self.stop_model is not None and not hasattr(self.stop_model, "gravity"):
            raise InvalidInputError("SafetyLimits.stop_model must have gravity(q)")

    def array(self, name: str) -> Any:
        """Return the validated per-joint array of field ``name`` (or ``None``)."""
        return self._arrays[name]

    @classmethod
    def from_model(
        cls,
        model: Any,
        *,
        stop_time: float = 0.05,
        position_margin: float = 0.0,
        **overrides: Any,
    ) -> SafetyLimits:
        """Limits from a model's URDF, braking damping from its inertia.

        Parameters
        ----------
        model : RobotModel or ClosedChainModel
            Its Pinocchio model's ``effortLimit``, ``velocityLimit`` and position limits
            (for a closed chain: those of the independent joints of the tree); a zero
            effort or velocity limit is no limit, nor is a position range that
            :func:`~regressor_ctrl._validation.bounded_limits` refuses (a bound beyond
            1e10, or ``lower >= upper``).
        stop_time : float
            Braking time constant (s): ``stop_damping = diag(H(q_0)) / stop_time`` at the
            model's neutral configuration.
        position_margin : float
            Added outside the position limits (rad), ``>= 0``.
        **overrides
            Any field of :class:`SafetyLimits` (e.g. ``max_age=0.005``).

        Raises
        ------
        InvalidInputError
            Non-positive ``stop_time`` or a negative margin.
        """
        stop_time = as_scalar("stop_time", stop_time, positive=True, unit="s")
        position_margin = as_scalar(
            "position_margin", position_margin, non_negative=True, unit="rad"
        )
        check_model("model", model, ("nv",), "a robot model (e.g. a RobotModel)")
        nv = int(model.nv)
        reduction = getattr(model, "reduction", None)
        pm = getattr(model, "pinocchio_model", None)
        fields: dict[str, Any] = {}
        if pm is not None:
            idx = np.asarray(reduction.independent) if reduction is not None else np.arange(nv)
            effort = np.asarray(pm.effortLimit, dtype=np.float64)[idx]
            vel = np.asarray(pm.velocityLimit, dtype=np.float64)[idx]
            lo = np.asarray(pm.lowerPositionLimit, dtype=np.float64)[idx]
            hi = np.asarray(pm.upperPositionLimit, dtype=np.float64)[idx]
            if reduction is not None:
                lo, hi = reduction.lower[idx], reduction.upper[idx]
            fields["torque_limit"] = np.where(effort > 0, effort, np.inf)
            fields["velocity_limit"] = np.where(vel > 0, vel, np.inf)
            margin, bounded = position_margin, bounded_limits(lo, hi)
            fields["position_lower"] = np.where(bounded, lo - margin, -np.inf)
            fields["position_upper"] = np.where(bounded, hi + margin, np.inf)
        q0 = model.neutral_configuration() if hasattr(model, "neutral_configuration") else None
        if q0 is not None and hasattr(model, "mass_matrix"):
            fields["stop_damping"] = np.diag(model.mass_matrix(q0)) / stop_time
        if hasattr(model, "gravity"):
            fields["stop_model"] = model
        fields.update(overrides)
        return cls(nv=nv, **fields)

    def stop_torque(self, q: np.ndarray | None, v: np.ndarray | None) -> np.ndarray:
        """``clip(g(q) - D v, +-torque_limit)`` (N.m), shape ``(nv,)``.

        ``q`` or ``v`` ``None`` (no finite measurement): no gravity, no damping term.
        """
        tau = np.zeros(self.nv)
        if q is not None and self.stop_model is not None:
            try:
                tau = np.asarray(self.stop_model.gravity(q), dtype=np.float64).copy()
            except Exception:  # a safe stop must not raise
                tau = np.zeros(self.nv)
            if not np.all(np.isfinite(tau)):
                tau = np.zeros(self.nv)
        if v is not None:
            tau = tau - self._arrays["stop_damping"] * v
        limit = self._arrays["torque_limit"]
        return tau if limit is None else np.clip(tau, -limit, limit)

    def check_size(self, nv: int) -> None:
        """Raise :class:`ShapeError` unless the limits are for ``nv`` joints."""
        if self.nv != nv:
            raise ShapeError("SafetyLimits.nv", (nv,), (self.nv,), hint="one limit per joint")

    def bounds_for(self, m: int) -> tuple[np.ndarray, np.ndarray] | None:
        """``estimate_bounds`` checked against an estimate of size ``m``."""
        bounds = self._arrays["estimate_bounds"]
        if bounds is not None and bounds[0].size != m:
            raise ShapeError("SafetyLimits.estimate_bounds", (m,), bounds[0].shape)
        return bounds


def as_measurement(name: str, x: Any, nv: int) -> np.ndarray:
    """``x`` as a float64 vector of shape ``(nv,)`` (NaN allowed: the watchdog checks)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (nv,):
        return x
    return as_vector(name, x, nv, finite=False)
