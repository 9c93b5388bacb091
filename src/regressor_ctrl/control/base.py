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
from abc import ABC, abstractmethod
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from .._validation import as_vector, check_finite, check_time

__all__ = ["Controller", "ControllerBase", "StepInputs"]

_F64 = np.dtype(np.float64)
_NDARRAY = np.ndarray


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


class StepInputs(NamedTuple):
    """One step's validated vectors: float64, finite, shapes ``(nv,)`` then ``(m,)``.

    For a Cartesian controller the desired fields hold ``x_d, xd_dot, xd_ddot``.
    """

    q: np.ndarray
    v: np.ndarray
    q_d: np.ndarray
    v_d: np.ndarray
    a_d: np.ndarray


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
) -> StepInputs:
    """Validate one step's measured and desired vectors (private helper).

    ``q`` and ``v`` must have shape ``(n,)``; the desired vectors shape ``(m,)``
    (default ``n``). Raises :class:`ShapeError` or :class:`NonFiniteError` naming the
    offending argument.
    """
    m = n if m is None else m
    # Hot path: five float64 ndarrays of the right shapes, returned as they are (what
    # np.asarray gives them back as anyway). A NaN/inf entry makes the sum of all entries
    # non-finite (inf - inf = nan; Python float sums never raise or warn); a finite sum
    # that overflows falls through to the exact per-argument checks below. One sum over
    # one list costs ~1 us against ~10 us for the general path (benchmarks/controller_step.py).
    if (
        type(q) is type(v) is type(q_d) is type(v_d) is type(a_d) is _NDARRAY
        and q.dtype is v.dtype is q_d.dtype is v_d.dtype is a_d.dtype is _F64
        and q.shape == v.shape == (n,)
        and q_d.shape == v_d.shape == a_d.shape == (m,)
        and math.isfinite(
            sum(q.tolist() + v.tolist() + q_d.tolist() + v_d.tolist() + a_d.tolist())
        )
    ):
        return StepInputs(q, v, q_d, v_d, a_d)
    names = ("q (measured)", "v (measured)", *desired)
    values = (q, v, q_d, v_d, a_d)
    sizes = (n, n, m, m, m)
    out = []
    for name, x, size in zip(names, values, sizes, strict=True):
        try:
            arr = np.asarray(x)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.dtype.kind not in "fiu" or arr.shape != (size,):
            arr = as_vector(name, x, size)  # raises the specific error (or reshapes a scalar)
        out.append(arr.astype(np.float64, copy=False))
    # One finiteness check for all five on the hot path; only if it fails, find which
    # argument is at fault.
    if not np.isfinite(np.concatenate(out)).all():
        for name, arr in zip(names, out, strict=True):
            check_finite(name, arr)
    return StepInputs(out[0], out[1], out[2], out[3], out[4])


class ControllerBase(ABC):
    """The shared step of the library's controllers: validate, then apply the law.

    ``__call__`` checks ``t`` (:func:`check_time`) and the five vectors (:meth:`_check`,
    by default :func:`check_step_inputs` with ``nv``), then returns
    ``_step(t, inputs)``. Subclasses set ``nv`` and implement :meth:`_step`.
    """

    nv: int

    def reset(self) -> None:  # noqa: B027 - a deliberate default: stateless laws
        """Nothing to reset: the law has no state (stateful controllers override this)."""

    def _check(self, q: Any, v: Any, q_d: Any, v_d: Any, a_d: Any) -> StepInputs:
        return check_step_inputs(self.nv, q, v, q_d, v_d, a_d)

    def __call__(self, t: float, q: Any, v: Any, q_d: Any, v_d: Any, a_d: Any) -> np.ndarray:
        """One control step at time ``t`` (s): torques ``tau``, shape ``(nv,)`` (N.m).

        Raises
        ------
        ShapeError, NonFiniteError
            A measurement or desired vector has the wrong shape or holds NaN/inf.
        InvalidInputError
            ``t`` is not a real number (or, for adaptive controllers, is earlier than the
            previous step's: call ``reset()``).
        """
        return self._step(check_time(t), self._check(q, v, q_d, v_d, a_d))

    @abstractmethod
    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        """Return the control law's torques at validated inputs ``x``, shape ``(nv,)``."""
