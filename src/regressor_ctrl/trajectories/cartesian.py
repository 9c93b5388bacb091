"""Task-space trajectories: a frame's desired position ``x_d(t)`` (m) and its derivatives.

A Cartesian trajectory is a :class:`regressor_ctrl.trajectories.Trajectory` of dimension 3
returning ``(x_d, x_d_dot, x_d_ddot)`` in world axes (m, m/s, m/s^2), with an attribute
``frame``: the name of the model frame that should follow it (for
:meth:`regressor_ctrl.protocol.KinematicModel.frame_position`). The simulator recognises
it by that attribute and logs the frame's position error in millimetres.

:class:`CartesianTrajectory` wraps any 3-D profile; the subclasses give the joint-space
profiles in task space (:class:`CartesianQuintic`, :class:`CartesianWaypoints`,
:class:`CartesianSinusoid`) plus a circle (:class:`CartesianCircle`) whose angle follows a
quintic, so it starts and ends at rest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_real_array, as_scalar, as_vector, check_model
from ..exceptions import InvalidInputError, ShapeError
from .base import Trajectory, TrajectoryBase
from .quintic import QuinticTrajectory
from .segments import MultiSegment
from .sinusoids import SinusoidTrajectory

__all__ = [
    "CartesianCircle",
    "CartesianQuintic",
    "CartesianSinusoid",
    "CartesianTrajectory",
    "CartesianWaypoints",
    "is_cartesian",
]


def is_cartesian(trajectory: object) -> bool:
    """Tell whether ``trajectory`` is task-space (has a string attribute ``frame``)."""
    return isinstance(getattr(trajectory, "frame", None), str)


class CartesianTrajectory(TrajectoryBase):
    """A 3-D profile ``x_d(t)`` (m) for the origin of the model frame ``frame``.

    Parameters
    ----------
    profile : Trajectory
        Any trajectory of ``dim == 3`` giving world-axis position, velocity, acceleration.
    frame : str
        Name of the frame (checked by the model when used).
    """

    def __init__(self, profile: Trajectory, frame: str) -> None:
        check_model("profile", profile, ("dim", "__call__"), "a trajectory of dimension 3")
        dim = profile.dim
        if not isinstance(dim, (int, np.integer)) or int(dim) != 3:
            raise ShapeError(
                "profile.dim",
                (3,),
                (dim,),
                hint="a Cartesian trajectory is a 3-D position in world axes",
            )
        if not isinstance(frame, str) or not frame:
            raise InvalidInputError(f"frame must be a frame name (str), got {frame!r}")
        self.profile = profile
        self.frame = frame
        self.dim = 3

    def __repr__(self) -> str:
        return f"{type(self).__name__}(frame={self.frame!r}, profile={self.profile!r})"

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(x_d, x_d_dot, x_d_ddot)`` at ``t`` (s), each of shape ``(3,)``."""
        return self.profile(t)


def _point(name: str, x: ArrayLike) -> np.ndarray:
    return as_vector(name, x, 3)


class CartesianQuintic(CartesianTrajectory):
    """Straight line from ``x_start`` to ``x_end`` with the quintic (minimum-jerk) timing.

    Parameters
    ----------
    x_start, x_end : array_like, shape (3,)
        End points in world axes (m).
    duration : float
        Motion time (s); the frame holds ``x_end`` afterwards.
    frame : str
        Frame that should follow the line.
    t0 : float, optional
        Start time (s).
    """

    def __init__(
        self,
        x_start: np.ndarray,
        x_end: np.ndarray,
        duration: float,
        frame: str,
        t0: float = 0.0,
    ) -> None:
        prof = QuinticTrajectory(
            _point("x_start", x_start), _point("x_end", x_end), duration, t0
        )
        super().__init__(prof, frame)


class CartesianWaypoints(CartesianTrajectory):
    """Quintic straight legs through task-space waypoints (see :class:`MultiSegment`).

    Parameters
    ----------
    waypoints : array_like, shape (n, 3)
        Points in world axes (m).
    durations : sequence of float, length n - 1
        Leg durations (s).
    frame : str
        Frame that should follow them.
    t0 : float, optional
        Start time (s).
    via_velocities : {"zero", "smooth"} or array_like (n, 3)
        As in :meth:`MultiSegment.through_waypoints`.
    """

    def __init__(
        self,
        waypoints: np.ndarray,
        durations: Sequence[float],
        frame: str,
        t0: float = 0.0,
        *,
        via_velocities: Literal["zero", "smooth"] | np.ndarray = "zero",
    ) -> None:
        W = as_real_array("waypoints", waypoints, ("n", 3))
        if W.ndim != 2 or W.shape[1] != 3:
            raise ShapeError("waypoints", ("n", 3), W.shape)
        prof = MultiSegment.through_waypoints(W, durations, t0, via_velocities=via_velocities)
        super().__init__(prof, frame)


class CartesianSinusoid(CartesianTrajectory):
    """Sum of sinusoids about a centre point, per world axis (see SinusoidTrajectory).

    Parameters
    ----------
    center : array_like, shape (3,)
        Offset (m).
    amplitudes : array_like, shape (3, K) or (3,)
        Amplitudes (m).
    frequencies : array_like, shape (K,) or (3, K)
        Frequencies (Hz).
    frame : str
        Frame that should follow it.
    phases : array_like broadcastable to (3, K), optional
        Phases (rad).
    """

    def __init__(
        self,
        center: np.ndarray,
        amplitudes: np.ndarray,
        frequencies: np.ndarray,
        frame: str,
        *,
        phases: np.ndarray | float = 0.0,
    ) -> None:
        A = as_real_array("amplitudes", amplitudes, (3, "K"))
        if A.shape[:1] != (3,):
            raise ShapeError("amplitudes", (3, "K"), A.shape)
        prof = SinusoidTrajectory(
            A, frequencies, phases=phases, offset=_point("center", center)
        )
        super().__init__(prof, frame)


class _CircleProfile(TrajectoryBase):
    """x = c + r (cos th u + sin th w), th(t) a quintic from th0 to th0 + 2 pi turns."""

    def __init__(
        self,
        center: np.ndarray,
        radius: float,
        u: np.ndarray,
        w: np.ndarray,
        theta: QuinticTrajectory,
    ) -> None:
        self.center, self.radius, self.u, self.w, self.theta = center, radius, u, w, theta
        self.dim = 3

    def __repr__(self) -> str:
        return (
            f"circle(center={self.center.tolist()}, radius={self.radius}, "
            f"theta={self.theta!r})"
        )

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        th, thd, thdd = self.theta(t)
        c, s = float(np.cos(th[0])), float(np.sin(th[0]))
        radial = c * self.u + s * self.w  # unit vector from the centre
        tangent = -s * self.u + c * self.w  # d radial / d theta
        r = self.radius
        x = self.center + r * radial
        xd = r * thd[0] * tangent
        xdd = r * thdd[0] * tangent - r * thd[0] ** 2 * radial
        return x, xd, xdd


class CartesianCircle(CartesianTrajectory):
    """Circle of ``radius`` about ``center`` in the plane normal to ``normal``.

    The angle follows a quintic from ``start_angle`` to ``start_angle + 2 pi turns`` over
    ``duration``, so the motion starts and ends at rest; then it holds the last point.
    ``x = center + radius (cos th u + sin th w)`` with ``(u, w, normal)`` right-handed; ``u``
    is the world x axis projected on the plane (the y axis if the normal is along x).

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre (m).
    radius : float
        Radius (m), ``> 0``.
    duration : float
        Time for all the turns (s).
    frame : str
        Frame that should follow the circle.
    normal : array_like, shape (3,), optional
        Plane normal; default ``(0, 0, 1)`` (the horizontal plane of the MIT arm).
    turns : float, optional
        Number of turns (may be fractional or negative for clockwise); default 1.
    start_angle : float, optional
        Initial angle ``th`` (rad) measured from ``u``; default 0.
    t0 : float, optional
        Start time (s).
    """

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        duration: float,
        frame: str,
        *,
        normal: ArrayLike = (0.0, 0.0, 1.0),
        turns: float = 1.0,
        start_angle: float = 0.0,
        t0: float = 0.0,
    ) -> None:
        c = _point("center", center)
        r = as_scalar("radius", radius, positive=True)  # m
        n = _point("normal", normal)
        nn = float(np.linalg.norm(n))
        if nn == 0:
            raise InvalidInputError("normal must be a non-zero vector")
        n = n / nn
        ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = ref - (ref @ n) * n
        u /= np.linalg.norm(u)
        w = np.cross(n, u)
        th0 = as_scalar("start_angle", start_angle, unit="rad")
        turns = as_scalar("turns", turns)
        theta = QuinticTrajectory([th0], [th0 + 2 * np.pi * turns], duration, t0)
        self.center, self.radius, self.normal = c, r, n
        super().__init__(_CircleProfile(c, r, u, w, theta), frame)
