"""The trajectory interface: desired position, velocity and acceleration at a time.

A trajectory is anything with an integer attribute ``dim`` and a call
``trajectory(t) -> (q_d, v_d, a_d)`` returning three float vectors of shape ``(dim,)``:
the desired position (rad or m), velocity and acceleration at time ``t`` (s). In joint
space ``dim`` is the robot's ``nv``; a Cartesian trajectory (see
:mod:`regressor_ctrl.trajectories.cartesian`) returns ``(x_d, x_d_dot, x_d_ddot)`` of a
frame's position and has ``dim == 3``.

The protocol is structural (:class:`typing.Protocol`): a user's own class works without
inheriting from anything here. :class:`TrajectoryBase` only adds conveniences
(:meth:`TrajectoryBase.sample`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .._validation import as_broadcast
from ..exceptions import ShapeError

__all__ = ["Trajectory", "TrajectoryBase", "sample"]


@runtime_checkable
class Trajectory(Protocol):
    """Desired motion ``t -> (q_d(t), v_d(t), a_d(t))``, each of shape ``(dim,)``."""

    @property
    def dim(self) -> int:
        """Size of the desired vectors."""
        ...

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(q_d, v_d, a_d)`` at time ``t`` (s), each of shape ``(dim,)``."""
        ...


def sample(
    trajectory: Trajectory, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Evaluate ``trajectory`` at each of ``times``.

    Parameters
    ----------
    trajectory : Trajectory
        Any object satisfying :class:`Trajectory`.
    times : array_like, shape (N,)
        Times (s), finite.

    Returns
    -------
    q_d, v_d, a_d : numpy.ndarray
        Each of shape ``(N, dim)``.

    Raises
    ------
    ShapeError
        If ``times`` is not one-dimensional, or the trajectory returns vectors of another
        shape than ``(dim,)``.
    InvalidInputError
        If ``times`` holds NaN or inf.
    """
    ts = as_broadcast("times", times, None, note="s", hint="")
    dim = int(trajectory.dim)
    out = np.empty((3, ts.size, dim))
    for i, t in enumerate(ts):
        for j, x in enumerate(trajectory(float(t))):
            x = np.asarray(x, dtype=np.float64)
            if x.shape != (dim,):
                raise ShapeError(
                    f"{type(trajectory).__name__}(t)[{j}]",
                    (dim,),
                    x.shape,
                    hint="a trajectory must return three vectors of shape (dim,)",
                )
            out[j, i] = x
    return out[0], out[1], out[2]


class TrajectoryBase:
    """Optional base class of the library's trajectories (adds :meth:`sample`)."""

    dim: int

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at each of ``times`` (shape ``(N,)``); see :func:`sample`."""
        return sample(self, times)  # type: ignore[arg-type]
