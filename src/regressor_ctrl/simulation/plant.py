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
from functools import partial
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .._validation import as_scalar, as_vector
from ..exceptions import (
    InvalidInputError,
    ModelError,
    NonFiniteError,
    SimulationDivergedError,
)
from .integrator import rk4_step
from .limits import check_steps_per_period
from .stiction import StickSlipFriction, StickSlipStepper

__all__ = ["Friction", "Plant", "RK4Plant", "default_plant_rate"]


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
    def from_imperfections(
        cls, imperfections: Any, nv: int
    ) -> Friction | StickSlipFriction | None:
        """Return the plant friction of an :class:`Imperfections` for ``nv`` joints.

        ``None`` without friction; a :class:`~regressor_ctrl.simulation.StickSlipFriction`
        when ``static_friction`` is set (stick-slip, integrated with its events by
        :class:`RK4Plant`); else the smooth :class:`Friction`.
        """
        res = imperfections.resolve(nv)
        if not res.has_friction:
            return None
        if res.static_friction is not None:
            return StickSlipFriction.from_imperfections(imperfections, nv)
        return cls(res.viscous, res.coulomb, res.coulomb_velocity)

    def __post_init__(self) -> None:
        # For a few joints Python floats beat numpy's per-call overhead (the RK4 plant
        # calls this 4 times per step): precomputed coefficient lists.
        vis, cou = self.viscous, self.coulomb
        small = vis is not None and cou is not None and vis.size <= 4
        lists = (vis.tolist(), cou.tolist()) if small else None  # type: ignore[union-attr]
        object.__setattr__(self, "_lists", lists)

    def __call__(self, v: np.ndarray) -> np.ndarray:
        """Friction torque opposing the motion (N.m), shape ``(nv,)``."""
        lists = self._lists  # type: ignore[attr-defined]  # set in __post_init__
        if lists is not None:
            inv, tanh = 1.0 / self.coulomb_velocity, math.tanh
            pairs = zip(*lists, v.tolist(), strict=True)
            return np.array([fv * x + fc * tanh(x * inv) for fv, fc, x in pairs])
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
    RunTooLargeError
        More than :data:`~regressor_ctrl.simulation.limits.MAX_STEPS_PER_PERIOD` steps.
    """
    ratio = rate * dt
    check_steps_per_period(ratio, 1.0 / dt)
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
        (e.g. a :class:`Friction`); default none. A
        :class:`~regressor_ctrl.simulation.StickSlipFriction` is integrated as a hybrid
        system instead (stuck joints held exactly, the stick/slip switches located inside
        the RK4 steps: :mod:`regressor_ctrl.simulation.stiction`, ``docs/stiction.md``).
    max_velocity : float, optional
        Divergence bound on ``|v_i|`` (rad/s or m/s), checked after every RK4 step;
        default 1e3.

    Attributes
    ----------
    model, rate, friction, max_velocity
        As given.
    time : float
        Simulated time since :meth:`reset` (s): ``periods * dt``.
    stick_slip : StickSlipStepper or None
        The hybrid integrator of a stick-slip friction (its modes and event count).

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
    (``ModelError``, ``LinAlgError``: e.g. a closed chain driven out of its range;
    ``NonFiniteError`` from a checked ``forward_dynamics`` met by a NaN or an overflow of
    an earlier stage; ``ArithmeticError``), the original exception as its ``__cause__``.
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
        rate = as_scalar("rate", rate, positive=True, unit="Hz")
        max_velocity = as_scalar("max_velocity", max_velocity, positive=True)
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
        self.stick_slip = (
            StickSlipStepper(self._fd, friction, nv)
            if isinstance(friction, StickSlipFriction)
            else None
        )

    @property
    def stuck(self) -> np.ndarray:
        """Joints held by static friction now, shape ``(nv,)`` bool (none without it)."""
        if self.stick_slip is None:
            return np.zeros(self._nv, dtype=bool)
        return self.stick_slip.stuck

    def friction_torque(self, tau: np.ndarray) -> np.ndarray:
        """Friction torque at the current state under the actuator torque ``tau`` (N.m).

        Shape ``(nv,)``. With stick-slip friction, a joint at rest that sticks gets the
        torque holding it (the one that makes its acceleration 0, within its break-away
        level); zeros without friction.
        """
        tau = as_vector("tau", tau, self._nv)
        if self.stick_slip is not None:
            return self.stick_slip.friction_torque(self._q, self._v, tau)
        if self.friction is None:
            return np.zeros(self._nv)
        return np.asarray(self.friction(self._v), dtype=np.float64)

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
        if type(dt) is not float or dt != self._dt:
            dt = as_scalar("dt", dt, positive=True, unit="s")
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
        if self.stick_slip is not None:
            self.stick_slip.reset()

    def step(self, tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold ``tau`` (N.m, ``(nv,)``) for ``dt`` s; return the new ``(q, v)`` (copies)."""
        m = self.substeps(dt)
        tau = as_vector("tau", tau, self._nv)  # (the hot path returns a float64 vector)
        q, v = self._step(tau, m, self._h, self._periods * dt)
        self._periods += 1
        self.time = self._periods * dt
        return q.copy(), v.copy()

    def _step(
        self, tau: np.ndarray, substeps: int, h: float, t0: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``substeps`` RK4 steps of ``h`` from time ``t0``; the state is kept (no copy)."""
        if self.stick_slip is not None:
            try:
                q, v = self.stick_slip.advance(
                    self._q, self._v, tau, substeps, h, t0, self.max_velocity
                )
            except _DYNAMICS_FAULTS as exc:
                raise _dynamics_failure(exc, self.stick_slip.step_time, self._nv) from exc
            self._q, self._v = q, v
            return q, v
        fd = self._fd
        fr = self.friction
        q, v = self._q, self._v
        vmax2, nv = self._vmax2, self._nv
        # rk4_step inlined (the same operations in the same order, so the same bits: the
        # tests check it), its step-size factors computed once per period
        h2 = 0.5 * h
        h22, hh2, h6, hs = h2 * h2, h * h2, h * h / 6.0, h / 6.0
        with np.errstate(over="ignore", invalid="ignore"):  # the state is checked below
            for j in range(substeps):
                try:
                    a1 = fd(q, v, tau if fr is None else tau - fr(v))
                    hv2 = h2 * v
                    q_mid = q + hv2
                    v2 = v + h2 * a1
                    a2 = fd(q_mid, v2, tau if fr is None else tau - fr(v2))
                    v3 = v + h2 * a2
                    a3 = fd(q_mid + h22 * a1, v3, tau if fr is None else tau - fr(v3))
                    q_full = q_mid + hv2
                    v4 = v + h * a3
                    a4 = fd(q_full + hh2 * a2, v4, tau if fr is None else tau - fr(v4))
                    s23 = a2 + a3
                    q, v = q_full + h6 * (a1 + s23), v + hs * (a1 + a4 + 2.0 * s23)
                except _DYNAMICS_FAULTS as exc:
                    # e.g. a closed chain driven out of its range, a singular inertia, a
                    # NaN from the dynamics met by a checked forward_dynamics, an overflow
                    raise _dynamics_failure(exc, t0 + j * h, nv) from exc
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
                        float(t0 + (j + 1) * h), np.flatnonzero(bad).tolist(), what,
                        cause="plant" if what == "non-finite state" else "speed",
                    )  # fmt: skip
        self._q, self._v = q, v
        return q, v


#: The exceptions of a plant's dynamics that are faults of the run (not programming
#: errors): _dynamics_failure turns them into a SimulationDivergedError.
_DYNAMICS_FAULTS: tuple[type[BaseException], ...] = (
    ModelError,
    np.linalg.LinAlgError,
    NonFiniteError,
    ArithmeticError,  # OverflowError, FloatingPointError (np.seterr), ZeroDivisionError
)


def _dynamics_failure(exc: BaseException, time: float, nv: int) -> SimulationDivergedError:
    """Return the :class:`SimulationDivergedError` (``cause="plant"``) of a failed dynamics.

    Parameters
    ----------
    exc : BaseException
        One of :data:`_DYNAMICS_FAULTS`, raised by the plant's dynamics at ``time`` (s).
    time : float
        Simulated time of the failing step (s).
    nv : int
        Number of joints. A :class:`NonFiniteError` names the joints whose ``q``, ``v`` or
        ``tau`` entry is not finite (the arguments of ``forward_dynamics`` all have shape
        ``(nv,)``); other failures concern every joint.
    """
    joints = list(range(nv))
    if isinstance(exc, NonFiniteError):
        named = sorted({i for i in exc.indices if 0 <= i < nv})
        joints = named or joints
        what = (
            "a non-finite value inside the plant's dynamics (a NaN or inf from the "
            "dynamics, or an overflow within the integration step)"
        )
    elif isinstance(exc, ArithmeticError):
        what = "an arithmetic fault inside the plant's dynamics (overflow)"
    else:
        what = "the plant's dynamics failed"
    return SimulationDivergedError(
        time, joints, f"{what} ({type(exc).__name__}: {exc})", cause="plant"
    )


#: Position error (rad) the default plant rate aims at over a whole run, and the safety
#: factor between it and the step-doubling probe's bound (see :func:`default_plant_rate`).
PLANT_RATE_TOLERANCE = 1e-9
PROBE_SAFETY_FACTOR = 30.0
#: Largest number of RK4 steps per control period the default rule picks.
MAX_SUBSTEPS = 16
_N_PROBES = 8


def _torque_along(model: Any, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Inverse dynamics ``H a + C v + g`` of ``model`` (N.m), its own or from the regressor."""
    inverse = getattr(model, "inverse_dynamics", None)
    if inverse is not None:
        return np.asarray(inverse(q, v, a), dtype=np.float64)
    return np.asarray(model.regressor(q, v, v, a), dtype=np.float64) @ np.asarray(
        model.parameters, dtype=np.float64
    )


def _sliding_accel(
    fd: Any, friction: StickSlipFriction, tau: np.ndarray, sigma: np.ndarray,
    q: np.ndarray, v: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """``fd(q, v, tau - friction.sliding(v, sigma))``: a probe sliding in directions sigma."""
    return np.asarray(fd(q, v, tau - friction.sliding(v, sigma)))


def default_plant_rate(
    model: Any,
    control_rate: float,
    trajectory: Any,
    duration: float,
    *,
    friction: Any = None,
    tol: float = PLANT_RATE_TOLERANCE,
) -> float:
    r"""Return the integration rate :func:`~regressor_ctrl.simulation.simulate` defaults to.

    **Accuracy rule** (step doubling at start-up). At ``K = min(8, N)`` instants ``t_i``
    spread over the run (``N`` control periods of ``dt``), start from the desired state
    ``(q_d(t_i), v_d(t_i))`` and hold the torque that makes the model follow the desired
    motion, ``tau_i = H a_d + C v_d + g`` (plus the plant friction). Integrating one
    period with ``m`` and with ``2m`` RK4 steps gives the error estimate of the ``m``-step
    result (Richardson, RK4 is 4th order):

    .. math::  e(m) = \tfrac{16}{15} \max_i \big(|q_m - q_{2m}|_\infty
               + dt\,|v_m - v_{2m}|_\infty\big)

    The rule takes the smallest ``m`` (at most :data:`MAX_SUBSTEPS` = 16) with
    ``e(m) <= tol / (30 N)``: the errors of the ``N`` periods add up to ``tol / 30``
    (default :data:`PLANT_RATE_TOLERANCE` = 1e-9 rad). ``m`` is predicted from ``e(1) ~ C``
    and ``e(m) ~ C / m^4``, then checked and raised until it passes. The rate is
    ``m * control_rate``.

    With a :class:`~regressor_ctrl.simulation.StickSlipFriction` the probes measure the
    smooth flow between its events (the plant locates the events itself): each probe
    slides in the direction of its desired velocity (``friction.sliding(v, sign(v_d))``).

    The probe follows the desired motion, not the closed loop, whose feedback, friction
    near zero speed and sensor noise amplify integration errors: the safety factor 30
    (:data:`PROBE_SAFETY_FACTOR`) is calibrated on the case study, where the closed loop
    differed from a converged run (plant at 8 kHz) by 17 to 30 times the probe's bound
    (1.7e-8 rad at 600 Hz, 5e-9 at 800 Hz). Measured with the rule: the MIT-arm case
    study (200 Hz control) gets 1 kHz, 1.9e-9 rad from the converged run (2 kHz:
    1.1e-10); the Panda payload run at 1 kHz control gets 2 kHz, 5e-13 rad from 10 kHz.
    Feedback gains stiff enough to matter at the plant's own time scale (``K_D / H`` near
    ``1 / dt``) need a higher ``plant_rate`` given explicitly. A Cartesian trajectory (no
    joint-space desired state) or a model without inverse dynamics or regressor gets the
    former default, ``10 * control_rate``.

    Parameters
    ----------
    model : DynamicsModel
        The plant's model.
    control_rate : float
        Control rate (Hz).
    trajectory : Trajectory
        The joint-space desired motion (a Cartesian one: see above).
    duration : float
        Simulated time (s).
    friction : callable, optional
        The plant friction ``friction(v) -> tau`` (N.m).
    tol : float
        Position error allowed over the run (rad).

    Returns
    -------
    float
        ``m * control_rate`` (Hz).
    """
    dt = 1.0 / control_rate
    n_periods = max(1, math.floor(duration * control_rate * (1.0 + 1e-9)))
    nv = int(model.nv)
    joint_space = not isinstance(getattr(trajectory, "frame", None), str)
    if not joint_space or not (
        hasattr(model, "inverse_dynamics") or hasattr(model, "regressor")
    ):
        return 10.0 * control_rate
    fd = getattr(model, "forward_dynamics_unchecked", model.forward_dynamics)
    probes = []
    n_probes = min(_N_PROBES, n_periods)
    try:
        for i in range(n_probes):
            t_i = i * n_periods * dt / n_probes
            qd, vd, ad = (np.array(x, dtype=np.float64) for x in trajectory(t_i))
            if not qd.shape == vd.shape == ad.shape == (nv,):
                return 10.0 * control_rate  # the loop's set-up reports the shapes
            tau = _torque_along(model, qd, vd, ad)
            if friction is not None:
                tau = tau + friction(vd)
            probes.append((qd, vd, tau))
    except (TypeError, ValueError, ModelError):  # the loop's set-up reports bad trajectories
        return 10.0 * control_rate
    limit = tol / PROBE_SAFETY_FACTOR / n_periods
    cache: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}

    def run(m: int) -> list[tuple[np.ndarray, np.ndarray]]:
        if m not in cache:
            out = []
            for q, v, tau in probes:
                if friction is None:

                    def f(qs, vs, tau=tau):
                        return fd(qs, vs, tau)
                elif isinstance(friction, StickSlipFriction):
                    # the smooth flow between the stick/slip events (which the plant
                    # locates): sliding in the desired motion's direction
                    f = partial(_sliding_accel, fd, friction, tau, np.sign(v))
                else:

                    def f(qs, vs, tau=tau):
                        return fd(qs, vs, tau - friction(vs))

                h = dt / m
                with np.errstate(all="ignore"):
                    for _ in range(m):
                        q, v = rk4_step(f, q, v, h)
                out.append((q, v))
            cache[m] = out
        return cache[m]

    def error(m: int) -> float:
        worst = 0.0
        for (q1, v1), (q2, v2) in zip(run(m), run(2 * m), strict=True):
            e = float(np.abs(q1 - q2).max() + dt * np.abs(v1 - v2).max())
            worst = max(worst, e if math.isfinite(e) else math.inf)
        return 16.0 / 15.0 * worst

    try:
        e1 = error(1)
        if e1 <= limit:
            return control_rate
        m = (
            2
            if not math.isfinite(e1)
            else min(MAX_SUBSTEPS, max(2, math.ceil((e1 / limit) ** 0.25)))
        )
        while m < MAX_SUBSTEPS and not error(m) <= limit:
            m = min(MAX_SUBSTEPS, m + max(1, m // 4))
    except (ModelError, np.linalg.LinAlgError, InvalidInputError):
        return 10.0 * control_rate  # e.g. a desired state a closed chain cannot reach
    return m * control_rate
