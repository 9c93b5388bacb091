"""The controller interface shared by every control law and the simulator.

A controller is any object with ``reset()`` and
``__call__(t, q, v, q_d, v_d, a_d) -> tau``: one control step at time ``t`` (s) from the
measured state ``(q, v)`` and the desired ``(q_d, v_d, a_d)``, all of shape ``(nv,)``
(rad, rad/s, rad/s^2), returning the joint torques ``tau`` of shape ``(nv,)`` (N.m).
Cartesian controllers take the desired frame position, velocity and acceleration instead
(shape ``(r,)``, see :mod:`regressor_ctrl.control.cartesian`).

Optional attributes a simulator may read after each step:

- ``a_hat``: current parameter estimate, shape ``(m,)`` (adaptive controllers only);
- ``parameter_names``: one name per entry of ``a_hat``;
- ``s``: the last sliding variable, shape ``(nv,)``.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np

from .._validation import as_vector, check_finite
from ..exceptions import InvalidInputError, NonFiniteError

__all__ = ["Controller"]


@runtime_checkable
class Controller(Protocol):
    """A joint-torque control law (see the module docstring)."""

    def reset(self) -> None:
        """Return to the initial state (estimates, held samples, step counter)."""
        ...

    def __call__(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_d: np.ndarray,
        v_d: np.ndarray,
        a_d: np.ndarray,
    ) -> np.ndarray:
        """One control step: torques ``tau``, shape ``(nv,)`` (N.m)."""
        ...


def check_time(t: float) -> float:
    """Return ``t`` as a float, raising :class:`NonFiniteError` for NaN/inf."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise InvalidInputError(f"t must be a real number (s), got {t!r}") from None
    if not math.isfinite(t):
        raise NonFiniteError("t", [0])
    return t


def check_step_inputs(
    n: int,
    q: np.ndarray,
    v: np.ndarray,
    q_d: np.ndarray,
    v_d: np.ndarray,
    a_d: np.ndarray,
    *,
    desired: tuple[str, str, str] = ("q_d", "v_d", "a_d"),
    m: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Validate one step's measured and desired vectors (private helper).

    ``q`` and ``v`` must have shape ``(n,)``; the desired vectors shape ``(m,)``
    (default ``n``). Raises :class:`ShapeError` or :class:`NonFiniteError` naming the
    offending argument.
    """
    m = n if m is None else m
    names = ("q (measured)", "v (measured)", *desired)
    values = (q, v, q_d, v_d, a_d)
    sizes = (n, n, m, m, m)
    out = []
    for name, x, size in zip(names, values, sizes, strict=True):
        try:
            arr = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.shape != (size,):
            arr = as_vector(name, x, size)  # raises the specific error (or reshapes a scalar)
        out.append(arr)
    # One finiteness check for all five on the hot path; only if it fails, find which
    # argument is at fault.
    if not np.isfinite(np.concatenate(out)).all():
        for name, arr in zip(names, out, strict=True):
            check_finite(name, arr)
    return out[0], out[1], out[2], out[3], out[4]
