"""A scale-aware adaptation gain: a scalar ``Gamma`` capped by the regressor's excitation.

A scalar ``Gamma`` treats parameters of very different sizes alike. On a 7-DoF arm the
regressor's columns span decades (a heavy link's gravity column is ~100 N.m per unit,
a wrist inertia's ~0.01), so with the ``Gamma = 1`` (SI units) that adapts a payload in
a second or two, the strongly excited directions adapt at hundreds of 1/s, which the
sampled (Euler) update cannot follow: the loop diverges within tens of milliseconds.
:func:`rate_limited_gamma` keeps the scalar gain where it is slow enough and caps the
adaptation rate where it is not.

Derivation. With ``a_tilde = a_hat - a`` the closed loop of the joint law is::

    H s_dot + (C + K_D) s = Y a_tilde,        a_tilde_dot = -Gamma Y^T s.

When the parameters adapt slowly compared with the sliding variable (which settles at the
rate ``K_D / H``, ``2 lambda`` for ``K_D = 2 lambda H``), ``s`` follows
``s ~ K_D^-1 Y a_tilde``, so ``a_tilde_dot ~ -Gamma Y^T K_D^-1 Y a_tilde``; averaged over
the desired trajectory, ``a_tilde_dot ~ -Gamma M a_tilde`` with the excitation matrix::

    M = 1/N sum_k Y_k^T K_D^-1 Y_k,     Y_k = Y(q_d(t_k), v_d(t_k), v_d(t_k), a_d(t_k))

(``Y`` at the desired states, where ``qr = q_d`` since the error is zero). A gain
``Gamma_0`` (scalar or diagonal) gives the rates ``eig(Gamma_0 M)``, unbounded as the
excitation grows. The gain::

    Gamma = (M / r_max + Gamma_0^-1)^-1

is the harmonic combination of ``Gamma_0`` and ``r_max M^-1``: for ``Gamma_0 = g I`` and
an eigenvector of ``M`` with excitation ``mu`` the rate is
``g mu r_max / (g mu + r_max) <= min(g mu, r_max)``: the scalar gain's rate ``g mu``
where that is small, the cap ``r_max`` (1/s) where the scalar gain would be too fast.
``Gamma`` is symmetric positive definite, equals ``Gamma_0`` when nothing is excited, and
is covariant: in other parameter units ``a' = C^-1 a`` (``Y' = Y C``) with
``Gamma_0' = C^-1 Gamma_0 C^-1`` it is ``C^-1 Gamma C^-1``, the same physical law.

The weakly excited directions (a payload's rotational inertia on a slow motion) keep the
modest ``Gamma_0``: normalising them to the cap too would make their estimates swing by
orders of magnitude on the residuals of the other parameters, and an inertia estimate far
above the joint's true inertia turns the ``-Lambda e_dot`` part of ``qr_ddot`` into a
derivative gain the sampled loop cannot take.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .._validation import as_gain_matrix
from ..exceptions import InvalidInputError
from ._parameters import as_parameterization

__all__ = ["excitation_matrix", "rate_limited_gamma"]


def excitation_matrix(
    parameterization: Any,
    trajectory: Callable[[float], tuple[Any, Any, Any]],
    Kd: Any,
    times: Any,
) -> np.ndarray:
    """Return ``M = 1/N sum_k Y_k^T K_D^-1 Y_k`` along the desired trajectory, (m, m).

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        What is adapted (as for :class:`AdaptiveController`); ``Y_k`` has its ``m``
        columns.
    trajectory : callable
        ``trajectory(t) -> (q_d, v_d, a_d)``, each shape ``(nv,)`` (rad, rad/s, rad/s^2).
    Kd : float or array_like, shape (nv,) or (nv, nv)
        The controller's ``K_D`` (N.m.s/rad), symmetric positive definite.
    times : array_like, shape (N,)
        Sample times (s), at least one.

    Returns
    -------
    numpy.ndarray, shape (m, m)
        Symmetric positive semi-definite. For ``a`` in the parameters' units,
        ``a^T M a`` is the mean of ``(Y a)^T K_D^-1 (Y a)`` (N.m.rad/s), and for a gain
        ``Gamma`` the eigenvalues of ``Gamma M`` are adaptation rates (1/s).

    Raises
    ------
    InvalidInputError
        ``times`` empty or not finite.
    GainError, ShapeError
        Bad ``Kd``.
    """
    param = as_parameterization(parameterization)
    model = param.model
    nv = int(model.nv)
    K = as_gain_matrix("Kd", Kd, nv)
    ts = np.asarray(times, dtype=np.float64).ravel()
    if ts.size == 0 or not np.all(np.isfinite(ts)):
        raise InvalidInputError(f"times must be a non-empty finite vector, got {times!r}")
    K_chol = np.linalg.cholesky(K)
    m = int(param.n_coordinates)
    M = np.zeros((m, m))
    for t in ts:
        q_d, v_d, a_d = trajectory(float(t))
        Y = param.project(model.regressor(q_d, v_d, v_d, a_d))
        W = np.linalg.solve(K_chol, Y)  # W^T W = Y^T K^-1 Y
        M += W.T @ W
    M /= ts.size
    return 0.5 * (M + M.T)


def rate_limited_gamma(
    parameterization: Any,
    trajectory: Callable[[float], tuple[Any, Any, Any]],
    Kd: Any,
    times: Any,
    *,
    gamma0: Any = 1.0,
    max_rate: float = 20.0,
) -> np.ndarray:
    """Return ``Gamma = (M / max_rate + Gamma_0^-1)^-1`` (see the module docstring), (m, m).

    Parameters
    ----------
    parameterization, trajectory, Kd, times
        As for :func:`excitation_matrix`.
    gamma0 : float or array_like, shape (m,)
        ``Gamma_0``, the scalar (or diagonal) gain in the parameters' SI units, used
        where the trajectory excites the parameters weakly.
    max_rate : float
        ``r_max`` (1/s), the cap on the adaptation rate of any direction along the
        desired trajectory; keep it well below the control rate (the default 20/s is
        ``2 lambda`` for the default ``lambda = 10``, the sliding variable's bandwidth).

    Returns
    -------
    numpy.ndarray, shape (m, m)
        Symmetric positive definite, in general not diagonal: pass it as ``Gamma`` to
        :class:`AdaptiveController` (without ``bounds``). ``Gamma M`` has its eigenvalues
        below ``max_rate``.

    Raises
    ------
    InvalidInputError
        ``max_rate`` not positive, or ``gamma0`` not positive finite (scalar or ``(m,)``).
    """
    if not (np.isfinite(max_rate) and max_rate > 0):
        raise InvalidInputError(f"max_rate must be a positive finite number, got {max_rate!r}")
    M = excitation_matrix(parameterization, trajectory, Kd, times)
    m = M.shape[0]
    g = np.asarray(gamma0, dtype=np.float64)
    if g.ndim == 0:
        g = np.full(m, float(g))
    if g.shape != (m,) or not np.all(np.isfinite(g)) or np.any(g <= 0):
        raise InvalidInputError(
            f"gamma0 must be a positive finite scalar or {m} positive values (Gamma_0's "
            f"diagonal), got {gamma0!r}"
        )
    G = np.linalg.inv(M / max_rate + np.diag(1.0 / g))
    return 0.5 * (G + G.T)
