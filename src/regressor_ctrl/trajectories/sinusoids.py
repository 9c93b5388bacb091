"""Sums of sinusoids, for persistently exciting trajectories (parameter convergence).

Coordinate ``j`` follows

    q_d,j(t) = offset_j + sum_k A_jk sin(w_jk t + phi_jk),       w_jk = 2 pi f_jk

    v_d,j(t) = sum_k A_jk w_jk cos(w_jk t + phi_jk)
    a_d,j(t) = -sum_k A_jk w_jk^2 sin(w_jk t + phi_jk)

A sum of ``K`` sinusoids of distinct frequencies excites up to ``2 K`` parameters per
coordinate; the adaptive law's estimates converge to the true values when the regressor
along the trajectory is persistently exciting (the paper's Remark 2).
"""

from __future__ import annotations

import numpy as np

from .._validation import as_broadcast, as_real_array, check_time
from ..exceptions import InvalidInputError, ShapeError
from .base import TrajectoryBase

__all__ = ["SinusoidTrajectory"]


_BROADCASTS = "or a shape that broadcasts to it"


class SinusoidTrajectory(TrajectoryBase):
    """Sum of sinusoids per coordinate (see the module docstring for the formulas).

    Parameters
    ----------
    amplitudes : array_like, shape (dim, K)
        ``A_jk`` (rad or m). A 1-D array means one sinusoid per coordinate (``K = 1``).
    frequencies : array_like, shape (K,) or (dim, K)
        ``f_jk`` in Hz (not rad/s), ``> 0``; a ``(K,)`` vector is shared by all coordinates.
    phases : array_like, broadcastable to (dim, K), optional
        ``phi_jk`` (rad); default 0.
    offset : array_like, shape (dim,), optional
        Centre ``offset_j`` (rad or m); default 0.

    Examples
    --------
    Two coordinates, two harmonics each:

    >>> traj = SinusoidTrajectory([[0.3, 0.1], [0.2, 0.1]], [0.5, 1.5],
    ...                           phases=[[0.0, 1.0], [0.5, 2.0]], offset=[0.5, 1.8])
    """

    def __init__(
        self,
        amplitudes: np.ndarray,
        frequencies: np.ndarray,
        *,
        phases: np.ndarray | float = 0.0,
        offset: np.ndarray | float = 0.0,
    ) -> None:
        A = as_real_array("amplitudes", amplitudes, ("dim", "K"))
        if A.ndim == 1:
            A = A[:, None]
        if A.ndim != 2 or A.size == 0:
            raise ShapeError("amplitudes", ("dim", "K"), A.shape)
        shape = (A.shape[0], A.shape[1])
        self.amplitudes = as_broadcast("amplitudes", A, shape, hint=_BROADCASTS)
        self.frequencies = as_broadcast(
            "frequencies", frequencies, shape, positive=True, note="Hz", hint=_BROADCASTS
        )
        self.phases = as_broadcast("phases", phases, shape, hint=_BROADCASTS)
        self.offset = as_broadcast("offset", offset, shape[0])
        self.dim = shape[0]
        with np.errstate(over="ignore", invalid="ignore"):  # checked below
            self._w = 2.0 * np.pi * self.frequencies
            self._Aw = self.amplitudes * self._w
            self._Aw2 = self._Aw * self._w
        if not np.all(np.isfinite(self._Aw2)):
            raise InvalidInputError(
                "amplitudes * (2 pi frequencies)^2, the peak accelerations, overflow: give "
                "amplitudes and frequencies of a motion a robot can follow"
            )

    def __repr__(self) -> str:
        return (
            f"SinusoidTrajectory(dim={self.dim}, harmonics={self.amplitudes.shape[1]}, "
            f"frequencies={self.frequencies.tolist()} Hz)"
        )

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(q_d, v_d, a_d)`` at time ``t`` (s), each of shape ``(dim,)``."""
        arg = self._w * check_time(t) + self.phases
        s, c = np.sin(arg), np.cos(arg)
        return (
            self.offset + (self.amplitudes * s).sum(axis=1),
            (self._Aw * c).sum(axis=1),
            -(self._Aw2 * s).sum(axis=1),
        )
