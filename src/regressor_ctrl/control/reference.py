"""Tracking errors and the Slotine-Li reference signals (paper eqs. (5) and (8)).

Notation (all vectors of shape ``(nv,)``, SI units, radians):

- ``e = q - q_d``                          position tracking error (the paper's q tilde)
- ``e_dot = v - v_d``                      velocity tracking error
- ``qr_dot = v_d - Lambda e``              reference velocity, eq. (5)
- ``qr_ddot = a_d - Lambda e_dot``         reference acceleration (time derivative of (5))
- ``s = v - qr_dot = e_dot + Lambda e``    sliding variable, eq. (8)

``Lambda`` is a symmetric positive-definite ``(nv, nv)`` matrix (1/s). These functions are
the algebra only; the controllers validate their inputs once at their boundary.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "reference_acceleration",
    "reference_velocity",
    "sliding_variable",
    "tracking_error",
]


def tracking_error(
    q: np.ndarray, v: np.ndarray, q_d: np.ndarray, v_d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(e, e_dot) = (q - q_d, v - v_d)``, each of shape ``(nv,)`` (rad, rad/s)."""
    return np.subtract(q, q_d), np.subtract(v, v_d)


def reference_velocity(v_d: np.ndarray, e: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """Return the reference velocity ``qr_dot = v_d - Lambda e`` (eq. (5)), shape (nv,).

    Parameters
    ----------
    v_d : numpy.ndarray, shape (nv,)
        Desired velocity (rad/s).
    e : numpy.ndarray, shape (nv,)
        Position error ``q - q_d`` (rad).
    Lambda : numpy.ndarray, shape (nv, nv)
        Symmetric positive-definite gain (1/s).
    """
    return v_d - Lambda @ e


def reference_acceleration(
    a_d: np.ndarray, e_dot: np.ndarray, Lambda: np.ndarray
) -> np.ndarray:
    """Return the reference acceleration ``qr_ddot = a_d - Lambda e_dot``, shape (nv,).

    The exact time derivative of :func:`reference_velocity` (eq. (5)) for a constant
    ``Lambda``: ``d/dt (v_d - Lambda e) = a_d - Lambda e_dot``.

    Parameters
    ----------
    a_d : numpy.ndarray, shape (nv,)
        Desired acceleration (rad/s^2; m/s^2 for prismatic joints).
    e_dot : numpy.ndarray, shape (nv,)
        Velocity error ``v - v_d`` (rad/s; m/s).
    Lambda : numpy.ndarray, shape (nv, nv)
        Symmetric positive-definite gain (1/s).

    Returns
    -------
    numpy.ndarray, shape (nv,)
        ``qr_ddot`` (rad/s^2; m/s^2 for prismatic joints).
    """
    return a_d - Lambda @ e_dot


def sliding_variable(e_dot: np.ndarray, e: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """Return the sliding variable ``s = e_dot + Lambda e = v - qr_dot`` (eq. (8)), (nv,)."""
    return e_dot + Lambda @ e
