"""Fixed-step fourth-order Runge-Kutta for ``q_dot = v, v_dot = f(q, v)``.

One step of size ``h`` (classical RK4, global error ``O(h^4)``)::

    k1 = (v,            f(q, v))
    k2 = (v + h/2 a1,   f(q + h/2 v,        v + h/2 a1))
    k3 = (v + h/2 a2,   f(q + h/2 (v + h/2 a1), v + h/2 a2))
    k4 = (v + h a3,     f(q + h (v + h/2 a2),   v + h a3))
    q+ = q + h/6 (v + 2 (v + h/2 a1) + 2 (v + h/2 a2) + (v + h a3))
    v+ = v + h/6 (a1 + 2 a2 + 2 a3 + a4)

The configuration is a vector space (``nq == nv``): revolute and prismatic joints, or a
closed chain reduced to its independent coordinates.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["rk4_step"]


def rk4_step(
    accel: Callable[[np.ndarray, np.ndarray], np.ndarray],
    q: np.ndarray,
    v: np.ndarray,
    h: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Advance ``(q, v)`` by one RK4 step of ``h`` seconds under ``v_dot = accel(q, v)``.

    Parameters
    ----------
    accel : callable
        ``accel(q, v) -> a``, shape ``(nv,)`` (rad/s^2); called four times.
    q, v : numpy.ndarray, shape (nv,)
        State at the start of the step (not modified).
    h : float
        Step (s).

    Returns
    -------
    q_next, v_next : numpy.ndarray
        State after the step.
    """
    # Same classical RK4 with fewer vector operations: the position stages and update use
    # q + h/2 v2 = q + h/2 v + h^2/4 a1, q + h v3 = q + h v + h^2/2 a2, and
    # h/6 (v + 2 v2 + 2 v3 + v4) = h v + h^2/6 (a1 + a2 + a3).
    h2 = 0.5 * h
    a1 = accel(q, v)
    hv2 = h2 * v
    q_mid = q + hv2
    a2 = accel(q_mid, v + h2 * a1)
    a3 = accel(q_mid + (h2 * h2) * a1, v + h2 * a2)
    q_full = q_mid + hv2
    a4 = accel(q_full + (h * h2) * a2, v + h * a3)
    s23 = a2 + a3
    return (
        q_full + (h * h / 6.0) * (a1 + s23),
        v + (h / 6.0) * (a1 + a4 + 2.0 * s23),
    )
