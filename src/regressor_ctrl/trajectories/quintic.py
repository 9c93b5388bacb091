"""Fifth-order point-to-point polynomial (the paper's desired trajectory, section 4).

On ``t0 <= t <= t0 + T``, with ``tau = t - t0``, each coordinate follows

    q_d(t) = c0 + c1 tau + c2 tau^2 + c3 tau^3 + c4 tau^4 + c5 tau^5

whose six coefficients meet the boundary conditions ``q_d, v_d, a_d`` at both ends. With
the paper's conditions (zero velocity and acceleration at both ends) and ``h = q_end -
q_start`` this is the minimum-jerk profile

    q_d = q_start + h (10 u^3 - 15 u^4 + 6 u^5),   u = tau / T.

Outside the interval the trajectory holds its end points: ``(q_start, 0, 0)`` before ``t0``
and ``(q_end, 0, 0)`` after ``t0 + T``. The holds join the polynomial continuously in
velocity and acceleration when the corresponding boundary values are zero (the default);
with non-zero boundary velocities (via points of
:class:`regressor_ctrl.trajectories.MultiSegment`) the polynomial is meant to be
evaluated on its interval only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_real_array, as_scalar, as_vector, check_time
from ..exceptions import InvalidInputError, ShapeError
from .base import TrajectoryBase

__all__ = ["QuinticTrajectory", "quintic_coefficients"]


def quintic_coefficients(
    duration: float,
    q_start: np.ndarray,
    q_end: np.ndarray,
    v_start: np.ndarray,
    v_end: np.ndarray,
    a_start: np.ndarray,
    a_end: np.ndarray,
) -> np.ndarray:
    """Coefficients ``c0..c5`` of the quintic meeting the boundary conditions.

    Parameters
    ----------
    duration : float
        ``T > 0`` (s).
    q_start, q_end, v_start, v_end, a_start, a_end : numpy.ndarray, shape (dim,)
        Position, velocity and acceleration at ``tau = 0`` and ``tau = T``.

    Returns
    -------
    numpy.ndarray, shape (6, dim)
        Row ``i`` multiplies ``tau^i``.
    """
    T = float(duration)
    h = q_end - q_start
    c = np.empty((6, h.size))
    c[0] = q_start
    c[1] = v_start
    c[2] = 0.5 * a_start
    c[3] = (20 * h - (8 * v_end + 12 * v_start) * T - (3 * a_start - a_end) * T**2) / (
        2 * T**3
    )
    c[4] = (-30 * h + (14 * v_end + 16 * v_start) * T + (3 * a_start - 2 * a_end) * T**2) / (
        2 * T**4
    )
    c[5] = (12 * h - 6 * (v_end + v_start) * T + (a_end - a_start) * T**2) / (2 * T**5)
    return c


class QuinticTrajectory(TrajectoryBase):
    """Point-to-point fifth-order polynomial from ``q_start`` to ``q_end``, then hold.

    Parameters
    ----------
    q_start, q_end : array_like, shape (dim,)
        End points (rad, or m for prismatic joints / Cartesian use).
    duration : float
        Time ``T`` of the motion (s), ``> 0``.
    t0 : float, optional
        Start time (s); default 0.
    v_start, v_end, a_start, a_end : array_like, shape (dim,), optional
        Boundary velocities and accelerations; default zero (the paper's choice).

    Notes
    -----
    The paper's experiment: ``QuinticTrajectory(np.deg2rad([20, 100]),
    np.deg2rad([70, 160]), 0.5)`` (see ``docs/derivations.md``, section 5, for why the
    printed end point ``[70, 100]`` deg is replaced), held from 0.5 s to 1 s. The
    coefficients are derived in section 4 there.

    Examples
    --------
    >>> traj = QuinticTrajectory([0.0], [1.0], 2.0)
    >>> q_d, v_d, a_d = traj(1.0)          # half way: q_d = 0.5, peak velocity 0.9375
    """

    def __init__(
        self,
        q_start: ArrayLike,
        q_end: ArrayLike,
        duration: float,
        t0: float = 0.0,
        *,
        v_start: ArrayLike | None = None,
        v_end: ArrayLike | None = None,
        a_start: ArrayLike | None = None,
        a_end: ArrayLike | None = None,
    ) -> None:
        qs = np.atleast_1d(as_real_array("q_start", q_start, ("dim",)))
        dim = qs.size
        if dim == 0:
            raise ShapeError("q_start", ("dim>=1",), qs.shape, hint="no coordinate to move")
        self.q_start = as_vector("q_start", qs, dim).copy()
        self.q_end = as_vector("q_end", q_end, dim).copy()
        T = as_scalar("duration", duration, positive=True)  # s
        self.duration = T
        self.t0 = check_time(t0)
        zeros = np.zeros(dim)

        def bc(name: str, x: ArrayLike | None) -> np.ndarray:
            return zeros.copy() if x is None else as_vector(name, x, dim).copy()

        self.v_start, self.v_end = bc("v_start", v_start), bc("v_end", v_end)
        self.a_start, self.a_end = bc("a_start", a_start), bc("a_end", a_end)
        self.dim = dim
        try:
            with np.errstate(all="ignore"):  # checked below
                c = quintic_coefficients(
                    T, self.q_start, self.q_end, self.v_start, self.v_end, self.a_start,
                    self.a_end,
                )  # fmt: skip
        except OverflowError:
            c = np.full((6, dim), np.inf)
        if not np.all(np.isfinite(c)):
            raise InvalidInputError(
                f"duration = {T:g} s is too long for a quintic of these end points: its "
                "coefficients (in T^-5) are not representable; use a shorter duration"
            )
        self._c = c
        # derivative coefficients: v = sum i c_i tau^(i-1), a = sum i (i-1) c_i tau^(i-2)
        self._cv = c[1:] * np.arange(1, 6)[:, None]
        self._ca = c[2:] * (np.arange(2, 6) * np.arange(1, 5))[:, None]
        self._zeros = zeros
        self._zeros.setflags(write=False)

    @property
    def t_end(self) -> float:
        """End time ``t0 + duration`` (s)."""
        return self.t0 + self.duration

    def __repr__(self) -> str:
        return (
            f"QuinticTrajectory(q_start={self.q_start.tolist()}, q_end={self.q_end.tolist()}, "
            f"duration={self.duration}, t0={self.t0})"
        )

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(q_d, v_d, a_d)`` at time ``t`` (s), each of shape ``(dim,)``."""
        tau = (t if type(t) is float else check_time(t)) - self.t0
        if tau != tau:  # NaN
            check_time(t)
        if tau < 0.0:
            return self.q_start.copy(), self._zeros.copy(), self._zeros.copy()
        if tau > self.duration:
            return self.q_end.copy(), self._zeros.copy(), self._zeros.copy()
        t2 = tau * tau
        t3 = t2 * tau
        p = np.array([1.0, tau, t2, t3, t3 * tau, t3 * t2])
        return p @ self._c, p[:5] @ self._cv, p[:4] @ self._ca
