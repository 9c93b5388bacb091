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
:meth:`TimeScaledTrajectory.observe`. With ``rho = max_i |tau_i| / tau_max,i``:

- target rate ``r* = 1`` if ``rho <= threshold``, ``r* = r_min`` if ``rho >= 1``, linear in
  between: ``r* = 1 - (1 - r_min) (rho - threshold) / (1 - threshold)``;
- the rate then moves linearly towards ``r*`` over ``slowdown_time`` (if ``r* < r``) or
  ``recovery_time`` (if ``r* > r``): ``dr/dt = (r* - r) / T``, and stays at ``r*`` once it
  gets there.

Observed every control period ``dt < T``, this is a first-order filter of time constant
``T`` on the target rate. Between observations ``r(t)`` is piecewise linear and ``sigma(t)``
piecewise quadratic, both kept (as knots) so that the trajectory remains an exact function
of time that can be re-evaluated afterwards (e.g. for plots). ``dr/dt`` jumps at the knots,
so ``a_d`` is piecewise continuous: the desired acceleration changes at control instants,
where the controller samples it anyway.

Without observations (or with torques below ``threshold``), ``r = 1`` and the trajectory is
the base trajectory exactly. Slowing down shifts the end of a point-to-point motion later;
the base trajectory's holding phase then absorbs the delay.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from ..exceptions import InvalidInputError, ShapeError
from .base import Trajectory, TrajectoryBase, _time

__all__ = ["TimeScaledTrajectory"]


class TimeScaledTrajectory(TrajectoryBase):
    """A trajectory whose speed is lowered when the commanded torque nears its limit.

    Parameters
    ----------
    base : Trajectory
        The trajectory to play (its path is kept exactly).
    torque_limit : float or array_like, shape (dim,)
        ``tau_max`` per joint (N.m), ``> 0``; usually the plant's saturation.
    threshold : float, optional
        Fraction of ``tau_max`` above which slowing starts, in ``(0, 1)``; default 0.8.
    min_rate : float, optional
        Slowest rate ``r_min`` in ``(0, 1]``; default 0.2.
    slowdown_time, recovery_time : float, optional
        Time constants (s) of the rate when slowing down / speeding up again; defaults
        0.02 s and 0.2 s (slow fast, recover gently to avoid oscillating).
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
        slowdown_time: float = 0.02,
        recovery_time: float = 0.2,
        t0: float = 0.0,
    ) -> None:
        self.base = base
        self.dim = int(base.dim)
        lim = np.asarray(torque_limit, dtype=np.float64)
        try:
            lim = np.broadcast_to(lim, (self.dim,)).copy()
        except ValueError:
            raise ShapeError("torque_limit", (self.dim,), lim.shape) from None
        if not np.all(np.isfinite(lim) & (lim > 0)):
            raise InvalidInputError(
                f"torque_limit must be positive (N.m), got {torque_limit!r}"
            )
        self.torque_limit = lim
        self._inv_limit = 1.0 / lim
        if not 0.0 < threshold < 1.0:
            raise InvalidInputError(f"threshold must be in (0, 1), got {threshold!r}")
        if not 0.0 < min_rate <= 1.0:
            raise InvalidInputError(f"min_rate must be in (0, 1], got {min_rate!r}")
        for name, val in (("slowdown_time", slowdown_time), ("recovery_time", recovery_time)):
            if not (np.isfinite(val) and val > 0):
                raise InvalidInputError(f"{name} must be positive (s), got {val!r}")
        self.threshold = float(threshold)
        self.min_rate = float(min_rate)
        self.slowdown_time = float(slowdown_time)
        self.recovery_time = float(recovery_time)
        self.t0 = _time(t0)
        self.reset()

    # --- state ----------------------------------------------------------------------
    def reset(self) -> None:
        """Forget all observations: the clock runs at rate 1 again."""
        # knot k: time, sigma, rate, rate slope, target rate, time the ramp reaches it
        self._kt: list[float] = [self.t0]
        self._knots: list[tuple[float, float, float, float, float]] = [
            (self.t0, 1.0, 0.0, 1.0, np.inf)
        ]

    def target_rate(self, tau: np.ndarray) -> float:
        """Target rate ``r*`` for commanded torque ``tau`` (shape ``(dim,)``); see module."""
        rho = float(np.max(np.abs(tau) * self._inv_limit))
        if rho <= self.threshold:
            return 1.0
        if rho >= 1.0 or rho != rho:
            return self.min_rate
        return 1.0 - (1.0 - self.min_rate) * (rho - self.threshold) / (1.0 - self.threshold)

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
        """Report the torque ``tau`` (N.m, shape ``(dim,)``) commanded at time ``t`` (s).

        Sets the rate's slope from ``t`` on (see the module docstring).

        Raises
        ------
        InvalidInputError
            If ``t`` is earlier than the previous observation.
        """
        t = _time(t)
        if t < self._kt[-1]:
            raise InvalidInputError(
                f"observe(t={t}) is earlier than the last observation t={self._kt[-1]}; "
                "call reset() before replaying the trajectory"
            )
        sigma, r, _ = self._state(t)
        target = self.target_rate(np.asarray(tau, dtype=np.float64))
        if target == r:
            knot = (sigma, r, 0.0, target, np.inf)
        else:
            T = self.slowdown_time if target < r else self.recovery_time
            knot = (sigma, r, (target - r) / T, target, T)
        if t == self._kt[-1]:
            self._knots[-1] = knot
        else:
            self._kt.append(t)
            self._knots.append(knot)

    # --- evaluation -----------------------------------------------------------------
    def path_time(self, t: float) -> float:
        """``sigma(t)``: the base trajectory's time played at time ``t`` (s)."""
        return self._state(_time(t))[0]

    def rate(self, t: float) -> float:
        """``r(t) = dsigma/dt`` in ``[min_rate, 1]``."""
        return self._state(_time(t))[1]

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(q_d, v_d, a_d)`` at ``t`` (s) by the chain rule (see the module)."""
        sigma, r, rd = self._state(_time(t))
        p, dp, ddp = self.base(sigma)
        return np.asarray(p, dtype=np.float64), dp * r, ddp * (r * r) + dp * rd
