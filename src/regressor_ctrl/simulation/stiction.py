r"""Stick-slip joint friction, and its integration across the stick/slip switches.

The model (per joint ``i``; ``docs/stiction.md`` derives it and its integration):

.. math::

    \text{sliding } (v_i \ne 0):\quad
        f_i = \operatorname{sign}(v_i)\,\big(F_{c,i} + (F_{s,i} - F_{c,i})
              e^{-(v_i / v_{s,i})^2}\big) + f_{v,i}\, v_i

    \text{stuck } (v_i = 0):\quad
        f_i = \text{the torque that keeps } \dot v_i = 0,
        \quad\text{as long as } |f_i| \le F_{s,i}

in :math:`H(q)\,\dot v + C(q, v)\,v + g(q) = \tau - f`: ``F_s`` the break-away
(static) torque, ``F_c <= F_s`` the Coulomb level, ``f_v`` the viscous coefficient and
``v_s`` the Stribeck velocity (no Stribeck term, i.e. the friction drops to ``F_c`` as soon
as the joint slides, when it is ``None``).

The plant integrates this as a hybrid system (:class:`StickSlipStepper`, used by
:class:`~regressor_ctrl.simulation.RK4Plant` when it is given a
:class:`StickSlipFriction`):

- a **mode** per joint: stuck (``v_i = 0`` held, ``\dot v_i = 0``: a constraint whose
  torque ``f_i`` is solved from the dynamics) or sliding in a fixed direction
  ``sigma_i = +-1`` (the friction is then a smooth function of ``v_i``);
- within a mode the vector field is smooth and classical RK4 keeps its 4th order;
- after each RK4 step the **guards** are checked: a sliding joint whose velocity crossed
  zero (``sigma_i v_i < -``:data:`VELOCITY_EVENT_TOLERANCE`) or a stuck joint whose
  holding torque left the band (``|f_i| > F_s (1 +`` :data:`BREAKAWAY_TOLERANCE` ``)``).
  The first crossing is located inside the step (Illinois' regula falsi on the step
  length, each trial an RK4 step from the step's start), the state is taken there (the
  crossing joint's velocity set to exactly 0), the modes of the joints at rest are
  chosen again (:meth:`StickSlipStepper.settle`: stuck while the holding torque is within
  ``F_s``, else released in the direction of that torque), and the rest of the step is
  integrated in the new mode;
- at the start of every control period (the held torque changes) the modes of the
  joints at rest are chosen again. A period in which every joint is stuck is skipped:
  the state does not move and the holding torques are constant.

A stuck joint stays exactly still: its acceleration is set to 0 and its velocity is 0,
so RK4 leaves its position bit for bit. Events that begin and end inside one RK4 step
(a velocity reversing twice within ``1 / plant_rate``) are not seen.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import as_broadcast, check_not_below
from ..exceptions import InvalidInputError, ShapeError, SimulationDivergedError
from .integrator import rk4_step

__all__ = [
    "BREAKAWAY_TOLERANCE",
    "MAX_EVENTS_PER_STEP",
    "VELOCITY_EVENT_TOLERANCE",
    "StickSlipFriction",
    "StickSlipStepper",
]

#: A sliding joint stops when its velocity has crossed zero by more than this (rad/s or
#: m/s); it is then set to exactly 0. Rounding-level reversals of a joint just released
#: (its acceleration is ~0 at break-away with a Stribeck term) are not taken for stops.
VELOCITY_EVENT_TOLERANCE = 1e-12
#: A stuck joint breaks away when its holding torque exceeds ``F_s (1 + 1e-10)``; a joint
#: coming to rest sticks when it is at most ``F_s``. The margin keeps a joint released at
#: a located break-away from being stuck again by rounding.
BREAKAWAY_TOLERANCE = 1e-10
#: Most events (stops, break-aways) inside one RK4 step before the run is stopped.
MAX_EVENTS_PER_STEP = 32
#: Events are located to this fraction of the remaining step.
_LOCATE_TOLERANCE = 1e-12
_LOCATE_ITERATIONS = 200
#: Most joints at rest for which every stick/slip combination is tried (3^n) when the
#: greedy choice is not consistent.
_ENUMERATE_LIMIT = 8


@dataclass(frozen=True, eq=False)
class StickSlipFriction:
    r"""Stick-slip joint friction with a break-away torque (see the module docstring).

    Parameters
    ----------
    static : float or array_like (nv,)
        Break-away torque ``F_s`` (N.m or N), ``>= coulomb``; a joint with ``F_s = 0``
        has no dry friction (only viscous).
    coulomb : float or array_like (nv,), optional
        Coulomb level ``F_c`` (N.m), ``>= 0``; default 0.
    viscous : float or array_like (nv,), optional
        Viscous coefficient ``f_v`` (N.m.s/rad), ``>= 0``; default 0.
    stribeck_velocity : float or array_like (nv,), optional
        ``v_s`` (rad/s), ``> 0``; default ``None``: no Stribeck term.

    All are stored as float64 arrays of shape ``(nv,)``, ``nv`` the length of the first
    vector given (a scalar everywhere gives ``nv = 1``; build it for a robot with
    :meth:`from_imperfections`, or give vectors).

    Raises
    ------
    InvalidInputError
        Negative or non-finite values, ``static < coulomb`` on a joint, a non-positive
        Stribeck velocity.
    ShapeError
        Vectors of different lengths.
    """

    static: np.ndarray
    coulomb: np.ndarray | float = 0.0
    viscous: np.ndarray | float = 0.0
    stribeck_velocity: np.ndarray | float | None = None

    def __post_init__(self) -> None:
        sizes = {
            int(np.size(x))
            for x in (self.static, self.coulomb, self.viscous, self.stribeck_velocity)
            if x is not None and np.ndim(x) > 0
        }
        if len(sizes) > 1:
            raise ShapeError(
                "StickSlipFriction", (max(sizes),), (min(sizes),),
                hint=f"the per-joint vectors have different lengths {sorted(sizes)}",
            )  # fmt: skip
        nv = sizes.pop() if sizes else 1
        static = as_broadcast("StickSlipFriction.static", self.static, nv, non_negative=True)
        coulomb = as_broadcast(
            "StickSlipFriction.coulomb", self.coulomb, nv, non_negative=True
        )
        viscous = as_broadcast(
            "StickSlipFriction.viscous", self.viscous, nv, non_negative=True
        )
        check_not_below(
            "StickSlipFriction.static", static, coulomb, "StickSlipFriction.coulomb"
        )
        stribeck = None
        if self.stribeck_velocity is not None:
            stribeck = as_broadcast(
                "StickSlipFriction.stribeck_velocity", self.stribeck_velocity, nv,
                positive=True,
            )  # fmt: skip
        for name, value in (
            ("static", static), ("coulomb", coulomb), ("viscous", viscous),
            ("stribeck_velocity", stribeck),
        ):  # fmt: skip
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_excess", static - coulomb)
        object.__setattr__(self, "_inv_vs", None if stribeck is None else 1.0 / stribeck)
        lists = None
        if nv <= 4:  # exp(-(x * 0)^2) = 1 stands for "no Stribeck term": level F_c + 0
            inv_vs = np.zeros(nv) if stribeck is None else 1.0 / stribeck
            excess = np.zeros(nv) if stribeck is None else static - coulomb
            lists = (coulomb.tolist(), excess.tolist(), inv_vs.tolist(), viscous.tolist())
        object.__setattr__(self, "_lists", lists)

    @property
    def nv(self) -> int:
        """Number of joints."""
        return int(np.size(self.static))

    @property
    def dry(self) -> np.ndarray:
        """Joints with dry friction (``F_s > 0``), shape ``(nv,)`` bool."""
        return np.asarray(self.static) > 0

    @classmethod
    def from_imperfections(cls, imperfections: Any, nv: int) -> StickSlipFriction | None:
        """Return the stick-slip friction of an :class:`Imperfections` for ``nv`` joints.

        ``None`` when it has no ``static_friction``.
        """
        res = imperfections.resolve(nv)
        if res.static_friction is None:
            return None
        zero = np.zeros(nv)
        return cls(
            res.static_friction,
            zero if res.coulomb is None else res.coulomb,
            zero if res.viscous is None else res.viscous,
            res.stribeck_velocity,
        )

    def sliding(self, v: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        r"""Friction while sliding in the directions ``sigma`` (N.m), shape ``(nv,)``.

        ``f = sigma (F_c + (F_s - F_c) exp(-(v / v_s)^2)) + f_v v``: smooth in ``v``
        for a fixed ``sigma`` (+-1; 0 for a joint without dry friction). At ``v = 0`` the
        dry part is ``sigma F_s`` with a Stribeck term, ``sigma F_c`` without.
        """
        lists = self._lists  # type: ignore[attr-defined]  # set in __post_init__
        if lists is not None:  # a few joints: Python floats beat numpy's call overhead
            exp = math.exp
            return np.array([
                s * (fc + df * exp(-(x * iv) * (x * iv))) + fv * x
                for fc, df, iv, fv, x, s in zip(*lists, v.tolist(), sigma.tolist(),
                                                strict=True)
            ])  # fmt: skip
        inv = self._inv_vs  # type: ignore[attr-defined]
        if inv is None:
            level = self.coulomb
        else:
            x = v * inv
            level = self.coulomb + self._excess * np.exp(-(x * x))  # type: ignore[attr-defined]
        return sigma * level + self.viscous * v  # type: ignore[no-any-return]

    def __call__(self, v: np.ndarray) -> np.ndarray:
        """Kinetic friction ``sliding(v, sign(v))`` (N.m); its dry part is 0 at ``v = 0``.

        The torque of a stuck joint depends on the dynamics, not on ``v`` alone: the
        plant solves it (:class:`StickSlipStepper`). This is what the simulator's plant
        rate rule adds along the desired motion.
        """
        v = np.asarray(v, dtype=np.float64)
        return self.sliding(v, np.sign(v))


class StickSlipStepper:
    """The hybrid integrator of :class:`StickSlipFriction` (see the module docstring).

    Built by :class:`~regressor_ctrl.simulation.RK4Plant`; exposed there as
    ``plant.stick_slip`` for inspection.

    Parameters
    ----------
    forward_dynamics : callable
        ``fd(q, v, tau) -> a`` of the plant's model (rad/s^2), affine in ``tau``.
    friction : StickSlipFriction
        The joints' friction, ``friction.nv == nv``.
    nv : int
        Degrees of freedom.

    Attributes
    ----------
    stuck : numpy.ndarray, shape (nv,), bool
        The joints currently stuck (a copy).
    sigma : numpy.ndarray, shape (nv,)
        Sliding directions (+1, -1; 0 while unknown or for joints without dry friction).
    events : int
        Stops and break-aways located since :meth:`reset`.
    step_time : float
        Start (s) of the RK4 step being taken (of the failing one after an error).
    """

    def __init__(
        self,
        forward_dynamics: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
        friction: StickSlipFriction,
        nv: int,
    ) -> None:
        if not isinstance(friction, StickSlipFriction):
            raise InvalidInputError(
                f"friction must be a StickSlipFriction, got {type(friction).__name__}"
            )
        if friction.nv != nv:
            if friction.nv == 1:  # scalars given: one value per joint
                friction = StickSlipFriction(
                    np.repeat(friction.static, nv), np.repeat(friction.coulomb, nv),
                    np.repeat(friction.viscous, nv),
                    None if friction.stribeck_velocity is None
                    else np.repeat(friction.stribeck_velocity, nv),
                )  # fmt: skip
            else:
                raise ShapeError("StickSlipFriction", (nv,), (friction.nv,))
        self._fd = forward_dynamics
        self.friction = friction
        self.nv = nv
        self._dry = friction.dry
        self._static = np.asarray(friction.static, dtype=np.float64)
        self._breakaway = self._static * (1.0 + BREAKAWAY_TOLERANCE)
        self._stuck = np.zeros(nv, dtype=bool)
        self._idx = np.zeros(0, dtype=np.intp)  # flatnonzero(self._stuck)
        self._sliding = self._dry.copy()  # dry joints not stuck
        self._sigma = np.zeros(nv)
        self.events = 0
        self.step_time = 0.0

    def _set_modes(self, stuck: np.ndarray, sigma: np.ndarray) -> None:
        self._stuck, self._sigma = stuck, sigma
        self._idx = np.flatnonzero(stuck)
        self._sliding = self._dry & ~stuck

    # --- state -----------------------------------------------------------------------
    @property
    def stuck(self) -> np.ndarray:
        """Joints currently stuck, shape ``(nv,)`` bool (a copy)."""
        return self._stuck.copy()

    @property
    def sigma(self) -> np.ndarray:
        """Sliding directions, shape ``(nv,)`` (a copy)."""
        return self._sigma.copy()

    def reset(self) -> None:
        """Forget the modes (chosen again from the state at the next step)."""
        self._set_modes(np.zeros(self.nv, dtype=bool), np.zeros(self.nv))
        self.events = 0

    # --- the dynamics in a mode ---------------------------------------------------------
    def accel(
        self,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        stuck: np.ndarray | None = None,
        sigma: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        r"""Return ``(a, f)`` in a mode (default the current one), each shape ``(nv,)``.

        Sliding joints get ``f = friction.sliding(v, sigma)``. For the stuck set ``S``
        the holding torques solve ``a_S = 0``: with ``a0 = fd(q, v, tau - f_free)`` and
        the columns ``M_j = H^{-1} e_j`` (from ``fd`` itself, which is affine in the
        torque), ``a = a0 - M_S f_S`` and ``(M_S)_S f_S = a0_S``.
        """
        idx = self._idx if stuck is None else np.flatnonzero(stuck)
        sigma = self._sigma if sigma is None else sigma
        f = self.friction.sliding(v, sigma)
        fd = self._fd
        if not idx.size:
            return fd(q, v, tau - f), f
        f[idx] = 0.0
        u = tau - f
        a0 = fd(q, v, u)
        scale = 1.0 + float(np.abs(u).max())
        if idx.size == 1:  # one joint held: a scalar solve
            j = int(idx[0])
            pushed = u.copy()
            pushed[j] += scale
            col = (fd(q, v, pushed) - a0) * (1.0 / scale)
            f_j = float(a0[j] / col[j])
            a = a0 - col * f_j
            a[j] = 0.0
            f[j] = f_j
            return a, f
        cols = np.empty((self.nv, idx.size))
        for k, col_j in enumerate(idx.tolist()):
            pushed = u.copy()
            pushed[col_j] += scale
            cols[:, k] = (fd(q, v, pushed) - a0) * (1.0 / scale)
        f_s = np.linalg.solve(cols[idx, :], a0[idx])
        a = a0 - cols @ f_s
        a[idx] = 0.0
        f[idx] = f_s
        return a, f

    def _rk4(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float
    ) -> tuple[np.ndarray, np.ndarray]:
        def acc(qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
            return self.accel(qs, vs, tau)[0]

        return rk4_step(acc, q, v, h)

    def _guards(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Event functions, shape ``(nv,)``: an event when one is negative (inf: none)."""
        g = np.where(self._sliding, self._sigma * v + VELOCITY_EVENT_TOLERANCE, math.inf)
        idx = self._idx
        if idx.size:
            f = self.accel(q, v, tau)[1]
            g[idx] = self._breakaway[idx] - np.abs(f[idx])
        return g

    # --- modes -------------------------------------------------------------------------
    def _consistent(
        self, a: np.ndarray, f: np.ndarray, stuck: np.ndarray, released: np.ndarray,
        sigma: np.ndarray,
    ) -> bool:  # fmt: skip
        return bool(
            np.all(np.abs(f[stuck]) <= self._static[stuck])
            and np.all(sigma[released] * a[released] > 0)
        )

    def settle(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, at_rest: np.ndarray
    ) -> None:
        """Choose the modes of the joints ``at_rest`` (bool ``(nv,)``, their ``v`` is 0).

        All of them stuck if every holding torque is within ``F_s``; else the joint
        whose torque exceeds its ``F_s`` most (relative) is released in the direction of
        that torque, and so on. The result is checked (stuck: ``|f| <= F_s``; released:
        accelerating in its direction); if it is not consistent (possible when joints
        are coupled), every stick/slip combination is tried, fewest released first.
        The other joints keep their modes.
        """
        at_rest = at_rest & self._dry
        if not at_rest.any():
            return
        stuck = self._stuck.copy()
        sigma = self._sigma.copy()
        stuck[at_rest] = True
        sigma[at_rest] = 0.0
        a, f = self.accel(q, v, tau, stuck, sigma)
        over = at_rest & stuck & (np.abs(f) > self._static)
        while over.any():
            ratio = np.where(over, np.abs(f) / np.where(over, self._static, 1.0), -1.0)
            j = int(np.argmax(ratio))
            stuck[j] = False
            sigma[j] = 1.0 if f[j] > 0 else -1.0
            a, f = self.accel(q, v, tau, stuck, sigma)
            over = at_rest & stuck & (np.abs(f) > self._static)
        released = at_rest & ~stuck
        if not self._consistent(a, f, at_rest & stuck, released, sigma):
            found = self._enumerate(q, v, tau, at_rest)
            if found is not None:
                stuck, sigma = found
        self._set_modes(stuck, sigma)

    def _enumerate(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, at_rest: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Every stick / +1 / -1 combination of the joints at rest, fewest released first."""
        idx = np.flatnonzero(at_rest)
        if idx.size > _ENUMERATE_LIMIT:
            return None
        combos = sorted(
            itertools.product((0.0, 1.0, -1.0), repeat=idx.size),
            key=lambda c: sum(x != 0.0 for x in c),
        )
        for combo in combos:
            stuck, sigma = self._stuck.copy(), self._sigma.copy()
            for j, s in zip(idx, combo, strict=True):
                stuck[j], sigma[j] = s == 0.0, s
            a, f = self.accel(q, v, tau, stuck, sigma)
            if self._consistent(a, f, at_rest & stuck, at_rest & ~stuck, sigma):
                return stuck, sigma
        return None

    def friction_torque(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Return the friction (N.m, ``(nv,)``) at ``(q, v)`` under ``tau``.

        The holding torques of the joints at rest that stick, the sliding law for the
        others (modes chosen as at the start of a period; the stepper's own modes are
        left unchanged).
        """
        saved = self._stuck.copy(), self._sigma.copy()
        try:
            self._begin(q, v, tau)
            return self.accel(q, v, tau)[1]
        finally:
            self._set_modes(*saved)

    def _begin(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
        """Modes at the start of a period: joints with ``v == 0`` chosen again."""
        moving = self._dry & (v != 0.0)
        sigma, stuck = self._sigma.copy(), self._stuck.copy()
        fresh = moving & ((sigma == 0.0) | stuck)
        sigma[fresh] = np.sign(v[fresh])
        stuck[moving] = False
        self._set_modes(stuck, sigma)
        self.settle(q, v, tau, self._dry & (v == 0.0))

    # --- integration -------------------------------------------------------------------
    def _frozen(self) -> bool:
        return self._idx.size == self.nv

    def _locate(
        self, i: int, q: np.ndarray, v: np.ndarray, tau: np.ndarray, piece: float,
        hi: float, state_hi: tuple[np.ndarray, np.ndarray], g_hi: np.ndarray,
    ) -> tuple[float, tuple[np.ndarray, np.ndarray], np.ndarray]:  # fmt: skip
        """Locate the zero of guard ``i`` in ``(0, hi]`` (fractions of ``piece``).

        Illinois' regula falsi, bisecting when a step does not halve the bracket; returns
        the end of the final bracket (where the guard is negative), its state and guards.
        """
        lo, glo = 0.0, float(self._guards(q, v, tau)[i])
        ghi = float(g_hi[i])
        if not glo > 0:  # the guard was already crossed at the start: the event is now
            return 0.0, (q.copy(), v.copy()), self._guards(q, v, tau)
        side = 0
        width = hi - lo
        bisect = False
        for _ in range(_LOCATE_ITERATIONS):
            if hi - lo <= _LOCATE_TOLERANCE:
                break
            if bisect:
                t = 0.5 * (lo + hi)
            else:
                t = hi - ghi * (hi - lo) / (ghi - glo)
                if not lo < t < hi:
                    t = 0.5 * (lo + hi)
            state = self._rk4(q, v, tau, t * piece)
            g = self._guards(*state, tau)
            gt = float(g[i])
            if gt < 0:
                hi, ghi, state_hi, g_hi = t, gt, state, g
                if side == -1:
                    glo *= 0.5
                side = -1
            else:
                lo, glo = t, gt
                if side == 1:
                    ghi *= 0.5
                side = 1
            bisect = (hi - lo) > 0.5 * width  # safeguard: at least halve every two tries
            width = hi - lo
        return hi, state_hi, g_hi

    def _substep(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float, t0: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """One RK4 step of ``h`` with its events located and handled."""
        piece, events = h, 0
        while True:
            if self._frozen():
                return q, v
            q1, v1 = self._rk4(q, v, tau, piece)
            g1 = self._guards(q1, v1, tau)
            if not (g1 < 0).any():
                return q1, v1
            # the earliest crossing: locate a crossed guard; a guard still negative at
            # that instant crossed earlier (or at the same instant): locate it in turn
            theta, located = 1.0, set()
            while theta > 0.0:
                left = [j for j in np.flatnonzero(g1 < 0).tolist() if j not in located]
                if not left:
                    break
                located.add(left[0])
                theta, (q1, v1), g1 = self._locate(
                    left[0], q, v, tau, piece, theta, (q1, v1), g1
                )
            events += 1
            self.events += 1
            if events > MAX_EVENTS_PER_STEP:
                raise SimulationDivergedError(
                    float(t0), np.flatnonzero(self._dry).tolist(),
                    f"more than {MAX_EVENTS_PER_STEP} stick-slip events in one plant step "
                    f"of {h:g} s (the friction switches faster than the plant rate: raise "
                    "plant_rate)", cause="plant",
                )  # fmt: skip
            crossed = self._dry & ~self._stuck & (g1 < 0)
            v1 = v1.copy()
            v1[crossed] = 0.0
            self.settle(q1, v1, tau, self._stuck | crossed)
            q, v = q1, v1
            piece *= 1.0 - theta
            if not piece > 0:
                return q, v

    def advance(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, substeps: int, h: float,
        t0: float, max_velocity: float,
    ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """Hold ``tau`` for ``substeps`` RK4 steps of ``h`` from time ``t0``; new ``(q, v)``.

        Raises
        ------
        SimulationDivergedError
            A non-finite state, a speed at or above ``max_velocity``, or more than
            :data:`MAX_EVENTS_PER_STEP` events in one step. The dynamics' own failures
            (``ModelError``, ``LinAlgError``, ...) propagate, with :attr:`step_time` the
            start of the failing RK4 step; :class:`~regressor_ctrl.simulation.RK4Plant`
            turns them into a ``SimulationDivergedError``.
        """
        tau = np.asarray(tau, dtype=np.float64)
        self.step_time = float(t0)
        with np.errstate(over="ignore", invalid="ignore"):  # the state is checked below
            self._begin(q, v, tau)
            for j in range(substeps):
                if self._frozen():
                    break
                self.step_time = t0 + j * h
                q, v = self._substep(q, v, tau, h, self.step_time)
                bad = ~np.isfinite(q) | ~np.isfinite(v) | (np.abs(v) >= max_velocity)
                if bad.any():
                    finite = bool(np.all(np.isfinite(q)) and np.all(np.isfinite(v)))
                    raise SimulationDivergedError(
                        float(t0 + (j + 1) * h), np.flatnonzero(bad).tolist(),
                        f"speed above max_velocity = {max_velocity:g}" if finite
                        else "non-finite state",
                        cause="speed" if finite else "plant",
                    )  # fmt: skip
        return q, v
