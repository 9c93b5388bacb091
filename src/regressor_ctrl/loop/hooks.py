"""The optional hooks a control loop uses, as typed protocols resolved once at set-up.

A controller needs only ``__call__(t, q, v, q_d, v_d, a_d) -> tau``
(:class:`regressor_ctrl.control.base.Controller`) and a trajectory only ``dim`` and
``__call__(t) -> (q_d, v_d, a_d)``. The loop (:class:`~regressor_ctrl.loop.ControlLoop`
and :func:`~regressor_ctrl.simulation.simulate`) uses more when it is there:

=========================  ========================================================
hook                       what the loop does with it
=========================  ========================================================
``controller.reset()``     called once when the loop is reset (before a run)
``controller.a_hat``       :class:`Estimating`: the estimate after each step, shape
                           ``(m,)``, logged with ``parameter_names``; ``None`` means
                           "no estimate" (logged as absent)
``controller.s``           :class:`HasSlidingVariable`: the sliding variable after
                           each step, shape ``(nv,)``, logged
``controller.set_a_hat``   :class:`EstimateSettable`: used by the safety layer to
                           hold the estimate inside its bounds
``controller.observe_ap``  :class:`ObservesAppliedTorque`: told
``plied_torque(tau)``      ``observe_applied_torque(tau_applied)`` after each step (the
                           torque the actuators deliver over the coming period: in
                           ``simulate`` after delay, gain error and saturation; in a
                           ``ControlLoop`` with a safety torque limit, the clipped
                           torque it returns; composite adaptation, the saturation
                           rule of robust adaptation)
``controller.declare_im``  :class:`DeclaresImperfections`: told once at set-up, by
``perfections(...)``       :func:`~regressor_ctrl.simulation.simulate`, the simulated
                           sensor noise and torque limit (robust adaptation)
``controller.parameteri``  :class:`Parameterized`: ``parameterization.coordinates_of(
``zation``                 pi)`` gives the true value of ``a_hat`` for a plant of
                           parameters ``pi`` (the log's ``a_true``)
``trajectory.reset()``     called once when the loop is reset
``trajectory.frame``       :class:`CartesianTarget`: a string frame name makes the
                           trajectory task-space (``dim == 3``)
``trajectory.observe``     :class:`ObservingTrajectory`: told ``observe(t, tau)`` the
                           command after each step; ``rate(t)`` is logged
=========================  ========================================================

:func:`controller_hooks` and :func:`trajectory_hooks` look these up once (the loop then
calls bound methods, no per-step ``hasattr``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "CartesianTarget",
    "ControllerHooks",
    "DeclaresImperfections",
    "EstimateSettable",
    "Estimating",
    "HasSlidingVariable",
    "ObservesAppliedTorque",
    "ObservingTrajectory",
    "Parameterized",
    "TrajectoryHooks",
    "controller_hooks",
    "trajectory_hooks",
]


@runtime_checkable
class Estimating(Protocol):
    """A controller with a parameter estimate (adaptive controllers)."""

    @property
    def a_hat(self) -> np.ndarray:
        """Current estimate, shape ``(m,)``."""
        ...

    @property
    def parameter_names(self) -> Sequence[str]:
        """One name per entry of :attr:`a_hat`."""
        ...


@runtime_checkable
class HasSlidingVariable(Protocol):
    """A controller exposing its last sliding variable ``s = e_dot + Lambda e``."""

    @property
    def s(self) -> np.ndarray:
        """Sliding variable at the last step, shape ``(nv,)`` (rad/s)."""
        ...


@runtime_checkable
class EstimateSettable(Protocol):
    """A controller whose estimate can be overwritten (used to hold it in bounds)."""

    def set_a_hat(self, a_hat: np.ndarray) -> None:
        """Replace the current estimate, shape ``(m,)``."""
        ...


@runtime_checkable
class ObservesAppliedTorque(Protocol):
    """A controller that uses the applied (not the commanded) torque, e.g. composite."""

    def observe_applied_torque(self, tau: np.ndarray) -> None:
        """Be told the torque applied over the period after the last step (N.m)."""
        ...


@runtime_checkable
class DeclaresImperfections(Protocol):
    """A controller that sizes its adaptation from the sensors and actuators."""

    def declare_imperfections(
        self,
        *,
        velocity_noise_std: Any = None,
        encoder_resolution: Any = None,
        torque_limit: Any = None,
    ) -> None:
        """Be told the velocity noise (rad/s), encoder step (rad), torque limit (N.m)."""
        ...


@runtime_checkable
class Parameterized(Protocol):
    """A controller adapting ``a`` of a parameterisation ``pi = pi_known + S a``."""

    @property
    def parameterization(self) -> Any:
        """Has ``model`` (with ``n_params``) and ``coordinates_of(pi) -> a``."""
        ...


@runtime_checkable
class CartesianTarget(Protocol):
    """A task-space trajectory for the origin of a model frame."""

    @property
    def frame(self) -> str:
        """Frame name of the model."""
        ...


@runtime_checkable
class ObservingTrajectory(Protocol):
    """A trajectory that adapts to the commanded torque (e.g. time scaling)."""

    def observe(self, t: float, tau: np.ndarray) -> None:
        """Be told the command ``tau`` (N.m, ``(nv,)``) computed at ``t`` (s)."""
        ...

    def rate(self, t: float) -> float:
        """Its own rate at ``t`` (logged as ``extras["time_scale_rate"]``)."""
        ...


@dataclass(frozen=True)
class ControllerHooks:
    """The optional controller hooks found (bound methods or ``None``)."""

    reset: Callable[[], None] | None
    estimating: bool
    sliding: bool
    set_a_hat: Callable[[np.ndarray], None] | None
    observe_applied_torque: Callable[[np.ndarray], None] | None = None
    declare_imperfections: Callable[..., None] | None = None


@dataclass(frozen=True)
class TrajectoryHooks:
    """The optional trajectory hooks found (bound methods, frame name or ``None``)."""

    reset: Callable[[], None] | None
    frame: str | None
    observe: Callable[[float, np.ndarray], None] | None
    rate: Callable[[float], float] | None


def controller_hooks(controller: Any) -> ControllerHooks:
    """Look up the optional hooks of ``controller`` (see the module docstring).

    ``estimating`` and ``sliding`` are true when ``a_hat`` / ``s`` exist and are not
    ``None``.
    """
    reset = getattr(controller, "reset", None)
    setter = getattr(controller, "set_a_hat", None)
    applied = getattr(controller, "observe_applied_torque", None)
    declare = getattr(controller, "declare_imperfections", None)
    return ControllerHooks(
        reset=reset if callable(reset) else None,
        estimating=getattr(controller, "a_hat", None) is not None,
        sliding=getattr(controller, "s", None) is not None,
        set_a_hat=setter if callable(setter) else None,
        observe_applied_torque=applied if callable(applied) else None,
        declare_imperfections=declare if callable(declare) else None,
    )


def trajectory_hooks(trajectory: Any) -> TrajectoryHooks:
    """Look up the optional hooks of ``trajectory`` (see the module docstring)."""
    reset = getattr(trajectory, "reset", None)
    frame = getattr(trajectory, "frame", None)
    observe = getattr(trajectory, "observe", None)
    rate = getattr(trajectory, "rate", None) if observe is not None else None
    return TrajectoryHooks(
        reset=reset if callable(reset) else None,
        frame=frame if isinstance(frame, str) else None,
        observe=observe,
        rate=rate,
    )
