"""Chaining trajectories one after another (multi-segment motions through waypoints).

:class:`MultiSegment` plays segment ``k`` on ``[T_k, T_k + d_k)`` with ``T_k = t0 +
d_0 + ... + d_{k-1}``, evaluating the segment at its local time ``t - T_k``. Before ``t0``
the first segment is evaluated at negative local time and after the last switching time
the last segment keeps running on its own clock, so point-to-point segments
(:class:`regressor_ctrl.trajectories.QuinticTrajectory`) hold their end points there.

:meth:`MultiSegment.through_waypoints` builds the common case: one quintic per leg between
consecutive waypoints, at rest at every waypoint (``via_velocities="zero"``) or passing
through the via points with the usual heuristic velocity (``"smooth"``: the mean of the
two adjacent leg slopes when they have the same sign, zero otherwise; zero velocity and
acceleration at both ends either way).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_broadcast,
    as_flag,
    as_real_array,
    as_scalar,
    check_finite,
    check_model,
    check_time,
)
from ..exceptions import InvalidInputError, ShapeError
from .base import Trajectory, TrajectoryBase
from .quintic import QuinticTrajectory

__all__ = ["MultiSegment"]


class MultiSegment(TrajectoryBase):
    """Segments played one after another.

    Parameters
    ----------
    segments : sequence of Trajectory
        Each evaluated at its own local time (starting at 0); all of the same ``dim``.
    durations : sequence of float
        How long each segment plays (s), ``> 0``; same length as ``segments``.
    t0 : float, optional
        Start time of the first segment (s).
    check_continuity : bool, optional
        If true (default), require that each segment's position and velocity at the end of
        its slot equal the next segment's at local time 0 (to ``continuity_tol``).
    continuity_tol : float, optional
        Absolute tolerance of that check (rad or m, and per second), default ``1e-9``.

    Raises
    ------
    InvalidInputError
        Empty ``segments``, mismatched lengths, non-positive durations, or a jump between
        segments.
    ShapeError
        Segments of different dimensions.
    """

    def __init__(
        self,
        segments: Sequence[Trajectory],
        durations: ArrayLike,
        t0: float = 0.0,
        *,
        check_continuity: bool = True,
        continuity_tol: float = 1e-9,
    ) -> None:
        if isinstance(segments, (str, bytes)) or not isinstance(segments, Iterable):
            raise InvalidInputError(
                f"segments must be a list of trajectories, got {type(segments).__name__}"
            )
        segs = list(segments)
        for k, seg in enumerate(segs):
            check_model(f"segments[{k}]", seg, ("dim", "__call__"), "a trajectory")
        durs = as_real_array("segment durations", durations, ("n",)).ravel()
        check_continuity = as_flag("check_continuity", check_continuity)
        continuity_tol = as_scalar("continuity_tol", continuity_tol, non_negative=True)
        if not segs:
            raise InvalidInputError("MultiSegment needs at least one segment")
        if durs.size != len(segs):
            raise InvalidInputError(
                f"MultiSegment: {len(segs)} segments but {durs.size} durations; give one "
                "duration per segment"
            )
        durs = as_broadcast("segment durations", durs, durs.size, positive=True)  # s
        dim = int(segs[0].dim)
        for k, seg in enumerate(segs):
            if int(seg.dim) != dim:
                raise ShapeError(
                    f"segments[{k}].dim",
                    (dim,),
                    (int(seg.dim),),
                    hint="all segments must have the same dimension",
                )
        self.segments = segs
        self.durations = durs
        self.t0 = check_time(t0)
        self.dim = dim
        #: switching times T_k (s), shape (n_segments + 1,): start of each slot, then the end
        self.switch_times = self.t0 + np.concatenate([[0.0], np.cumsum(durs)])
        self._starts = self.switch_times[:-1].tolist()
        if check_continuity:
            for k in range(len(segs) - 1):
                q0, v0, _ = segs[k](float(durs[k]))
                q1, v1, _ = segs[k + 1](0.0)
                jump = max(float(np.max(np.abs(q1 - q0))), float(np.max(np.abs(v1 - v0))))
                if jump > continuity_tol:
                    raise InvalidInputError(
                        f"MultiSegment: segment {k} ends at q = {np.asarray(q0).tolist()}, "
                        f"v = {np.asarray(v0).tolist()} but segment {k + 1} starts at "
                        f"q = {np.asarray(q1).tolist()}, v = {np.asarray(v1).tolist()}; "
                        "make them meet or pass check_continuity=False"
                    )

    def __repr__(self) -> str:
        return (
            f"MultiSegment({len(self.segments)} segments, dim={self.dim}, "
            f"switch_times={self.switch_times.tolist()})"
        )

    @property
    def t_end(self) -> float:
        """End of the last segment's slot (s)."""
        return float(self.switch_times[-1])

    @classmethod
    def through_waypoints(
        cls,
        waypoints: np.ndarray,
        durations: Sequence[float],
        t0: float = 0.0,
        *,
        via_velocities: Literal["zero", "smooth"] | np.ndarray = "zero",
    ) -> MultiSegment:
        """Quintic legs through ``waypoints``.

        Parameters
        ----------
        waypoints : array_like, shape (n, dim)
            ``n >= 2`` points (rad or m).
        durations : sequence of float, length n - 1
            Duration of each leg (s).
        t0 : float, optional
            Start time (s).
        via_velocities : {"zero", "smooth"} or array_like of shape (n, dim)
            Velocity at each waypoint: zero (stop at each), the heuristic described in the
            module docstring, or given explicitly (the first and last are used too).
            Accelerations at the waypoints are zero.

        Returns
        -------
        MultiSegment
        """
        W = check_finite("waypoints", as_real_array("waypoints", waypoints, ("n>=2", "dim")))
        if W.ndim == 1:
            W = W[:, None]
        if W.ndim != 2 or W.shape[0] < 2 or W.shape[1] < 1:
            raise ShapeError("waypoints", ("n>=2", "dim>=1"), W.shape)
        durs = as_real_array("leg durations", durations, ("n - 1",)).ravel()
        n = W.shape[0]
        if durs.size != n - 1:
            raise InvalidInputError(
                f"{n} waypoints need {n - 1} leg durations, got {durs.size}"
            )
        durs = as_broadcast("leg durations", durs, durs.size, positive=True)  # s
        if isinstance(via_velocities, str):
            if via_velocities == "zero":
                V = np.zeros_like(W)
            elif via_velocities == "smooth":
                slopes = np.diff(W, axis=0) / durs[:, None]
                V = np.zeros_like(W)
                same = np.sign(slopes[:-1]) == np.sign(slopes[1:])
                V[1:-1] = np.where(same, 0.5 * (slopes[:-1] + slopes[1:]), 0.0)
            else:
                raise InvalidInputError(
                    f"via_velocities must be 'zero', 'smooth' or an array, "
                    f"got {via_velocities!r}"
                )
        else:
            V = as_real_array("via_velocities", via_velocities, W.shape)
            if V.shape != W.shape:
                raise ShapeError("via_velocities", W.shape, V.shape)
        legs = [
            QuinticTrajectory(W[k], W[k + 1], float(durs[k]), v_start=V[k], v_end=V[k + 1])
            for k in range(n - 1)
        ]
        return cls(legs, durs, t0)

    def segment_index(self, t: float) -> int:
        """Index of the segment playing at time ``t`` (0 before ``t0``, last after the end)."""
        k = int(np.searchsorted(self._starts, check_time(t), side="right")) - 1
        return min(max(k, 0), len(self.segments) - 1)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(q_d, v_d, a_d)`` at time ``t`` (s), each of shape ``(dim,)``."""
        k = self.segment_index(t)
        return self.segments[k](float(t) - self._starts[k])
