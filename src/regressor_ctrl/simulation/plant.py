r"""The simulated robot: what a control loop drives for one control period at a time.

A :class:`Plant` holds the TRUE state ``(q, v)`` of a robot and advances it under a
torque held constant (zero-order hold) for one control period::

    plant.reset(q0, v0)
    q, v = plant.step(tau, dt)     # tau (nv,) in N.m, held for dt seconds

The torque is the ACTUATOR torque, after the loop's actuator model (delay, gain error,
saturation: :class:`~regressor_ctrl.simulation.Imperfections`). Everything that acts
inside the period belongs to the plant: its rigid-body dynamics, the integration at its
own rate, and its friction, which depends on the velocity inside the period and is given
to the plant when it is built (:class:`Friction`). The sensor side (quantization, noise)
and the actuator side stay in the loop, so two plants differ only in their physics.

:class:`RK4Plant` is the built-in implementation: any
:class:`~regressor_ctrl.protocol.DynamicsModel` (a tree, a reduced closed chain, or the
closed tree's ``constraintDynamics`` from
:meth:`~regressor_ctrl.closed_chain.ClosedChainModel.constraint_plant`) integrated by
fixed-step RK4 (:func:`~regressor_ctrl.simulation.rk4_step`) ``substeps`` times per
period, with the dynamics

.. math::  H(q)\,\dot v + C(q, v)\,v + g(q) = \tau - \tau_f(v),
           \qquad \tau_f(v) = f_v\,v + f_c \tanh(v / v_c)

:func:`regressor_ctrl.simulation.simulate` accepts a model (wrapped in an
:class:`RK4Plant` automatically) or any object satisfying :class:`Plant` (e.g. a MuJoCo
model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .._validation import as_vector
from ..exceptions import InvalidInputError, ModelError, SimulationDivergedError
from .integrator import rk4_step

__all__ = ["Friction", "Plant", "RK4Plant"]


@runtime_checkable
class Plant(Protocol):
    """A simulated robot advanced one control period at a time (see the module docstring).

    Implementations integrate at their own rate inside :meth:`step`, include the
    plant-side friction they were built with, and never see sensor or actuator
    imperfections (the loop applies those).
    """

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (length of ``q``, ``v`` and ``tau``)."""
        ...

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set the true state, ``q`` and ``v`` of shape ``(nv,)`` (rad, rad/s)."""
        ...

    def step(self, tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold the actuator torque ``tau`` (N.m, ``(nv,)``) for ``dt`` s; return ``(q, v)``.

        The returned arrays are the new true state (copies, shape ``(nv,)``).
        """
        ...


@dataclass(frozen=True, eq=False)
class Friction:
    """Plant friction ``tau_f(v) = viscous * v + coulomb * tanh(v / coulomb_velocity)``.

    Parameters
    ----------
    viscous : numpy.ndarray, shape (nv,), or None
        Viscous coefficients (N.m.s/rad), ``>= 0``; ``None`` for none.
    coulomb : numpy.ndarray, shape (nv,), or None
        Coulomb levels (N.m), ``>= 0``; ``None`` for none.
    coulomb_velocity : float
        Smoothing velocity of the Coulomb term (rad/s), ``> 0``.

    Build it from the simulator's settings with :meth:`from_imperfections`.
    """

    viscous: np.ndarray | None
    coulomb: np.ndarray | None
    coulomb_velocity: float = 0.01

    @classmethod
    def from_imperfections(cls, imperfections: Any, nv: int) -> Friction | None:
        """Return the friction of an :class:`Imperfections` for ``nv`` joints, or None."""
        res = imperfections.resolve(nv)
        if not res.has_friction:
            return None
        return cls(res.viscous, res.coulomb, res.coulomb_velocity)

    def __call__(self, v: np.ndarray) -> np.ndarray:
        """Friction torque opposing the motion (N.m), shape ``(nv,)``."""
        out = 0.0 if self.viscous is None else self.viscous * v
        if self.coulomb is not None:
            out = out + self.coulomb * np.tanh(v * (1.0 / self.coulomb_velocity))
        return out  # type: ignore[return-value]


def steps_per_period(dt: float, rate: float) -> int:
    """Return the number of plant steps of ``1 / rate`` in a period ``dt`` (an integer).

    Raises
    ------
    InvalidInputError
        If ``rate * dt`` is not an integer (to 1e-9 relative) or is below 1.
    """
    ratio = rate * dt
    m = round(ratio)
    if m < 1 or abs(ratio - m) > 1e-9 * ratio:
        control_rate = 1.0 / dt
        lower = max(1, math.floor(ratio)) * control_rate
        raise InvalidInputError(
            f"plant_rate ({rate:g} Hz) must be an integer multiple of control_rate "
            f"({control_rate:g} Hz), so that the plant step 1/plant_rate divides the control "
            f"period 1/control_rate; got a ratio of {ratio:g} (try plant_rate={lower:g} or "
            f"{math.ceil(ratio) * control_rate:g})"
        )
    return m


class RK4Plant:
    """A :class:`~regressor_ctrl.protocol.DynamicsModel` integrated by fixed-step RK4.

    Parameters
    ----------
    model : DynamicsModel
        The true system (its own parameters), ``nq == nv``; its ``forward_dynamics(q, v,
        tau)`` is called 4 times per RK4 step, or ``forward_dynamics_unchecked`` when it
        has one (the same without input validation: the plant's state and torques are
        finite float64 arrays of shape ``(nv,)``, checked after every step).
    rate : float
        Integration rate (Hz): each :meth:`step` of ``dt`` seconds takes
        ``round(rate * dt)`` RK4 steps, which must be an integer.
    friction : callable, optional
        ``friction(v) -> tau_f`` (N.m), subtracted from the held torque at every stage
        (e.g. a :class:`Friction`); default none.
    max_velocity : float, optional
        Divergence bound on ``|v_i|`` (rad/s or m/s), checked after every RK4 step;
        default 1e3.

    Attributes
    ----------
    model, rate, friction, max_velocity
        As given.
    time : float
        Simulated time since :meth:`reset` (s): ``periods * dt``.

    Raises
    ------
    ModelError
        ``model`` has no ``forward_dynamics`` or ``nq != nv`` (an
        :class:`~regressor_ctrl.exceptions.UnsupportedJointError` naming the joints when
        the model has a Pinocchio tree).
    InvalidInputError
        Non-positive ``rate`` or ``max_velocity``.

    Notes
    -----
    :meth:`step` raises :class:`~regressor_ctrl.exceptions.SimulationDivergedError` (with
    the time of the failing RK4 step, measured from :meth:`reset`) on a non-finite
    state, a speed at or above ``max_velocity``, or a failure of the model's dynamics
    (``ModelError``, ``LinAlgError``: e.g. a closed chain driven out of its range).
    """

    def __init__(
        self,
        model: Any,
        rate: float,
        *,
        friction: Any = None,
        max_velocity: float = 1e3,
    ) -> None:
        for attr in ("nv", "forward_dynamics"):
            if not hasattr(model, attr):
                raise ModelError(
                    f"plant {type(model).__name__} has no {attr!r}; a plant must satisfy "
                    "regressor_ctrl.protocol.DynamicsModel"
                )
        nv = int(model.nv)
        if int(getattr(model, "nq", nv)) != nv:
            from ..dynamics.coordinates import require_vector_configuration

            require_vector_configuration(
                model, "the simulator (it integrates q_dot = v) and the controllers"
            )
        rate = float(rate)
        if not (math.isfinite(rate) and rate > 0):
            raise InvalidInputError(f"rate must be a positive finite number, got {rate!r}")
        max_velocity = float(max_velocity)
        if not (math.isfinite(max_velocity) and max_velocity > 0):
            raise InvalidInputError(
                f"max_velocity must be a positive finite number, got {max_velocity!r}"
            )
        if friction is not None and not callable(friction):
            raise InvalidInputError(
                "friction must be callable as friction(v) -> tau, got "
                f"{type(friction).__name__}"
            )
        self.model = model
        # validation once at the boundary: the state and torques inside are float64 (nv,)
        self._fd = getattr(model, "forward_dynamics_unchecked", model.forward_dynamics)
        self.rate = rate
        self.friction = friction
        self.max_velocity = max_velocity
        self._nv = nv
        self._vmax2 = max_velocity * max_velocity
        self._dt = math.nan
        self._substeps = 0
        self._h = 0.0
        self._periods = 0
        self.time = 0.0
        self._q = np.zeros(nv)
        self._v = np.zeros(nv)

    @property
    def nv(self) -> int:
        """Number of degrees of freedom."""
        return self._nv

    @property
    def q(self) -> np.ndarray:
        """True configuration (a copy), shape ``(nv,)``."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """True velocity (a copy), shape ``(nv,)``."""
        return self._v.copy()

    def __repr__(self) -> str:
        return f"RK4Plant({self.model!r}, rate={self.rate:g})"

    def substeps(self, dt: float) -> int:
        """Return the number of RK4 steps in a period of ``dt`` s (see steps_per_period)."""
        if dt != self._dt:
            self._substeps = steps_per_period(dt, self.rate)
            self._h = dt / self._substeps
            self._dt = dt
        return self._substeps

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set the true state (shape ``(nv,)`` each) and the time to 0."""
        self._q = as_vector("q", q, self._nv).copy()
        self._v = as_vector("v", v, self._nv).copy()
        self._periods = 0
        self.time = 0.0

    def step(self, tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold ``tau`` (N.m, ``(nv,)``) for ``dt`` s; return the new ``(q, v)`` (copies)."""
        m = self.substeps(dt)
        q, v = self._step(tau, m, self._h, self._periods * dt)
        self._periods += 1
        self.time = self._periods * dt
        return q.copy(), v.copy()

    def _step(
        self, tau: np.ndarray, substeps: int, h: float, t0: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``substeps`` RK4 steps of ``h`` from time ``t0``; the state is kept (no copy)."""
        fd = self._fd
        friction = self.friction
        if friction is None:

            def f(qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
                return fd(qs, vs, tau)
        else:

            def f(qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
                return fd(qs, vs, tau - friction(vs))

        q, v = self._q, self._v
        vmax2, nv = self._vmax2, self._nv
        with np.errstate(over="ignore", invalid="ignore"):  # the state is checked below
            for j in range(substeps):
                try:
                    q, v = rk4_step(f, q, v, h)
                except (ModelError, np.linalg.LinAlgError) as exc:
                    # e.g. a closed chain driven out of its range, a singular inertia
                    raise SimulationDivergedError(
                        float(t0 + j * h), list(range(nv)),
                        f"the plant's dynamics failed ({type(exc).__name__}: {exc})",
                    ) from exc  # fmt: skip
                # fast test: |v_i| <= ||v|| < max_velocity, and NaN fails the comparison
                # (q's update is a combination of the velocities v_next is built from)
                if not (v @ v < vmax2 and math.isfinite(q.sum())):
                    bad = ~np.isfinite(q) | ~np.isfinite(v) | (np.abs(v) >= self.max_velocity)
                    if not bad.any():
                        continue  # the norm is large but every joint is within the bound
                    what = (
                        "non-finite state"
                        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)))
                        else f"speed above max_velocity = {self.max_velocity:g}"
                    )
                    raise SimulationDivergedError(
                        float(t0 + (j + 1) * h), np.flatnonzero(bad).tolist(), what
                    )
        self._q, self._v = q, v
        return q, v
