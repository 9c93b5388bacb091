"""Time scaling: slow a trajectory down when the commanded torques approach saturation.

The paper (implementation aspects): when the actuators saturate, "reduce the speed of the
desired trajectories, which in turn reduces the magnitude of the torques". Here the base
trajectory ``p`` is played on a path clock ``sigma(t)`` whose rate ``r = dsigma/dt`` lies
in ``[r_min, 1]``::

    q_d(t) = p(sigma),   v_d(t) = p'(sigma) r,   a_d(t) = p''(sigma) r^2 + p'(sigma) dr/dt

(exact chain rule; ``p'``, ``p''`` are the base trajectory's velocity and acceleration at its
own time ``sigma``). The path is never changed, only the speed along it.

The rate law
------------
At each control step the simulator reports the commanded torque through
:meth:`TimeScaledTrajectory.observe`. With ``rho = max_i |tau_i| / tau_max,i`` and the
saturation margin ``u = clip((rho - threshold) / (1 - threshold), 0, 1)``:

- ``u > 0`` and ``tau . p'(sigma) >= 0`` (the torque pushes along the path: the motion is
  speeding up): slow down, ``dr/dt = -rate_slope u``;
- ``u > 0`` and ``tau . p'(sigma) < 0`` (the torque brakes): hold the rate,
  ``dr/dt = 0``, since slowing down now would add the braking term ``p' dr/dt`` to the
  torque; the rate lowered while speeding up already scales the braking torques by
  about ``r^2``;
- ``u = 0``: recover, ``dr/dt = min(rate_slope, (1 - r) / recovery_time)``;

and ``r`` stops at ``min_rate`` and 1. The slope is bounded because the slowing itself asks
for the acceleration ``p' dr/dt``; ``rate_slope`` (1/s) trades how fast the torque is
relieved against that extra demand. (For a Cartesian base trajectory, whose ``p'`` is a
task-space vector, the braking test is skipped: it always slows down near saturation.)

Between observations ``r(t)`` is piecewise linear and ``sigma(t)`` piecewise quadratic, both
kept (as knots) so that the trajectory remains an exact function of time that can be
re-evaluated afterwards (e.g. for plots). ``dr/dt`` jumps at the knots, so ``a_d`` is
piecewise continuous: the desired acceleration changes at control instants, where the
controller samples it anyway.

Without observations (or with torques below ``threshold``), ``r = 1`` and the trajectory is
the base trajectory exactly. Slowing down shifts the end of a point-to-point motion later;
the base trajectory's holding phase then absorbs the delay.

This is a reactive law (it sees the torque only once it is high): it lowers the peak
torque and the tracking error of a too-fast motion (see the tests for measured numbers)
but does not guarantee the limit; a planner that knows the model would be needed for that.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from .._validation import as_broadcast, as_fraction, as_int, as_scalar, check_model, check_time
from ..exceptions import InvalidInputError, ShapeError
from .base import Trajectory, TrajectoryBase
from .cartesian import is_cartesian

__all__ = ["TimeScaledTrajectory"]


class TimeScaledTrajectory(TrajectoryBase):
    """A trajectory whose speed is lowered when the commanded torque nears its limit.

    Parameters
    ----------
    base : Trajectory
        The trajectory to play (its path is kept exactly).
    torque_limit : float or array_like, shape (n_joints,)
        ``tau_max`` per joint (N.m), ``> 0``; usually the plant's saturation. A scalar
        applies to every joint.
    threshold : float, optional
        Fraction of ``tau_max`` above which slowing starts, in ``(0, 1)``; default 0.8.
    min_rate : float, optional
        Slowest rate ``r_min`` in ``(0, 1]``; default 0.2.
    rate_slope : float, optional
        Largest ``|dr/dt|`` (1/s); default 10.
    recovery_time : float, optional
        Time constant (s) of the return to ``r = 1`` once the torque is low; default 0.2.
    t0 : float, optional
        Time (s) from which the clock may run slow; ``sigma(t) = t`` before it.

    Notes
    -----
    Stateful: :meth:`observe` appends knots, :meth:`reset` clears them (the simulator
    calls both). Observation times must not decrease.
    """

    def __init__(
        self,
        base: Trajectory,
        torque_limit: float | np.ndarray,
        *,
        threshold: float = 0.8,
        min_rate: float = 0.2,
        rate_slope: float = 10.0,
        recovery_time: float = 0.2,
        t0: float = 0.0,
    ) -> None:
        check_model("base", base, ("dim", "__call__"), "a trajectory")
        self.base = base
        self.dim = as_int("base.dim", base.dim, minimum=1)
        if is_cartesian(base):
            #: frame of a Cartesian base trajectory (so the simulator treats this one alike)
            self.frame = base.frame  # type: ignore[attr-defined]
        self._power_test = not is_cartesian(base)
        lim = as_broadcast("torque_limit", torque_limit, None, positive=True)  # N.m
        self.torque_limit = lim
        self._inv_limit = 1.0 / lim
        self.threshold = as_fraction("threshold", threshold)
        self.min_rate = as_fraction("min_rate", min_rate, include_one=True)
        self.rate_slope = as_scalar("rate_slope", rate_slope, positive=True, unit="1/s")
        self.recovery_time = as_scalar("recovery_time", recovery_time, positive=True, unit="s")
        self.t0 = check_time(t0)
        self.reset()

    def __repr__(self) -> str:
        return (
            f"TimeScaledTrajectory({self.base!r}, torque_limit={self.torque_limit.tolist()}, "
            f"threshold={self.threshold}, min_rate={self.min_rate})"
        )

    # --- state ----------------------------------------------------------------------
    def reset(self) -> None:
        """Forget all observations: the clock runs at rate 1 again."""
        # knot k: sigma, rate, rate slope, bound the ramp stops at, time it takes to reach it
        self._t_observed = -np.inf
        self._kt: list[float] = [self.t0]
        self._knots: list[tuple[float, float, float, float, float]] = [
            (self.t0, 1.0, 0.0, 1.0, np.inf)
        ]

    def saturation_margin(self, tau: np.ndarray) -> float:
        """Return the saturation margin ``u`` in ``[0, 1]`` of a commanded torque.

        ``u = clip((rho - threshold) / (1 - threshold), 0, 1)`` with the torque ratio
        ``rho = max_i |tau_i| / tau_max,i`` (dimensionless): 0 while every joint is below
        ``threshold`` of its limit, 1 at or above the limit, linear in between.

        Parameters
        ----------
        tau : numpy.ndarray, shape (n_joints,)
            Commanded torque (N.m; N for prismatic joints). Any shape that broadcasts
            against :attr:`torque_limit` (shape ``(n_joints,)`` or ``(1,)``) is accepted.

        Returns
        -------
        float
            ``u`` (dimensionless). A NaN torque gives 1 (treated as saturated, the safe
            side: the clock slows down).
        """
        rho = float(np.max(np.abs(tau) * self._inv_limit))
        if rho != rho:
            return 1.0
        return min(1.0, max(0.0, (rho - self.threshold) / (1.0 - self.threshold)))

    def _state(self, t: float) -> tuple[float, float, float]:
        """``(sigma, r, dr/dt)`` at time ``t``."""
        k = bisect_right(self._kt, t) - 1
        if k < 0:
            return t, 1.0, 0.0
        tk = self._kt[k]
        sk, rk, rd, rt, ramp = self._knots[k]
        tau = t - tk
        if tau <= ramp:
            return sk + rk * tau + 0.5 * rd * tau * tau, rk + rd * tau, rd
        return sk + rk * ramp + 0.5 * rd * ramp * ramp + rt * (tau - ramp), rt, 0.0

    def observe(self, t: float, tau: np.ndarray) -> None:
        """Report the torque ``tau`` (N.m, shape ``(n_joints,)``) commanded at time ``t`` (s).

        Sets the rate's slope from ``t`` on (see the module docstring).

        Raises
        ------
        InvalidInputError
            If ``t`` is earlier than the previous observation.
        """
        t = check_time(t)
        if t < self._t_observed:
            raise InvalidInputError(
                f"observe(t={t}) is earlier than the last observation t={self._t_observed}; "
                "call reset() before replaying the trajectory"
            )
        self._t_observed = t
        if t < self.t0:
            return  # the clock runs at rate 1 before t0
        sigma, r, _ = self._state(t)
        tau = np.asarray(tau, dtype=np.float64)
        if tau.shape != self.torque_limit.shape and self.torque_limit.size != 1:
            raise ShapeError("tau", self.torque_limit.shape, tau.shape)
        u = self.saturation_margin(tau)
        if u > 0.0:
            braking = False
            if self._power_test and tau.shape == (self.dim,):
                braking = float(tau @ self.base(sigma)[1]) < 0.0
            slope = 0.0 if braking else -self.rate_slope * u
        else:
            slope = min(self.rate_slope, (1.0 - r) / self.recovery_time)
        bound = self.min_rate if slope < 0 else 1.0
        if slope == 0.0 or (slope < 0 and r <= self.min_rate) or (slope > 0 and r >= 1.0):
            knot = (sigma, r, 0.0, r, np.inf)
        else:
            knot = (sigma, r, slope, bound, (bound - r) / slope)
        if t == self._kt[-1]:
            self._knots[-1] = knot
        elif knot[2] == 0.0 and self._state(t)[2] == 0.0 and self._state(t)[1] == r:
            pass  # the clock keeps running as it was: no new knot needed
        else:
            self._kt.append(t)
            self._knots.append(knot)

    # --- evaluation -----------------------------------------------------------------
    def path_time(self, t: float) -> float:
        """``sigma(t)``: the base trajectory's time played at time ``t`` (s)."""
        return self._state(check_time(t))[0]

    def rate(self, t: float) -> float:
        """``r(t) = dsigma/dt`` in ``[min_rate, 1]``."""
        return self._state(check_time(t))[1]

    def rate_derivative(self, t: float) -> float:
        """``dr/dt`` at time ``t`` (1/s): the slope set by the last observation, or 0."""
        return self._state(check_time(t))[2]

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the desired ``(q_d, v_d, a_d)`` at time ``t`` by the chain rule.

        ``q_d = p(sigma)``, ``v_d = p'(sigma) r``, ``a_d = p''(sigma) r^2 + p'(sigma)
        dr/dt`` with ``sigma = sigma(t)`` and ``r = r(t)`` from the knots observed so far
        (see the module docstring). Does not change the state.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        q_d, v_d, a_d : numpy.ndarray, each shape (dim,)
            Position (rad; m for prismatic joints), velocity (rad/s; m/s) and
            acceleration (rad/s^2; m/s^2); for a Cartesian base trajectory, the frame's
            position (m), velocity (m/s) and acceleration (m/s^2).
        """
        sigma, r, rd = self._state(check_time(t))
        p, dp, ddp = self.base(sigma)
        return np.asarray(p, dtype=np.float64), dp * r, ddp * (r * r) + dp * rd
