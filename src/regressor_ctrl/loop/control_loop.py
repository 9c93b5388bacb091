"""One controller-side step, the same for a simulation and a real robot's callback.

:class:`ControlLoop` wraps a controller and a trajectory. Each call
``tau = loop.step(t, q_meas, v_meas)``:

1. evaluates the reference ``(q_d, v_d, a_d) = trajectory(t)``;
2. runs the controller ``tau_cmd = controller(t, q_meas, v_meas, q_d, v_d, a_d)`` and
   tells an observing trajectory the command (:mod:`~regressor_ctrl.loop.hooks`);
3. with a :class:`~regressor_ctrl.loop.SafetyLimits`, runs the safety layer around 1-2
   (watchdog on the measurement, state limits, estimate bounds, torque clipping, and the
   latched safe stop on a fault: see :mod:`~regressor_ctrl.loop.safety`); with a torque
   limit, tells the controller the torque it returns, clipped, through the hook
   ``observe_applied_torque`` (:mod:`~regressor_ctrl.loop.hooks`): an adaptive
   controller told the same limit (``declare_imperfections(torque_limit=...)``) then
   skips the update of the clipped joints (``AdaptationOptions(saturation="stop")``), as
   in :func:`~regressor_ctrl.simulation.simulate`;
4. records its own latency (:class:`TimingStats`: p50/p99/max, overruns of ``period``).

On hardware, call it from the robot's periodic callback with the sensor readings and
send the returned torque (``examples/realtime_loop.py`` does so at 1 kHz against a plant
in another process). :func:`regressor_ctrl.simulation.simulate` is built on the same
step: it measures its plant (sensor imperfections), calls :meth:`ControlLoop.step`,
applies its actuator model and integrates its :class:`~regressor_ctrl.simulation.Plant`.

Without a ``safety`` (``None``) the step is a bare pass-through: what simulations use
by default, so that their numbers are the control law's alone; do not run a robot so.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._validation import MAX_JOINTS, as_flag, as_int, as_scalar
from ..exceptions import InvalidInputError, RegressorCtrlError, ShapeError
from .hooks import controller_hooks, trajectory_hooks
from .safety import Fault, SafetyLimits, as_measurement

__all__ = ["ControlLoop", "TimingStats"]

_perf_ns = time.perf_counter_ns


class TimingStats:
    """Per-step latency of a loop (the time spent inside :meth:`ControlLoop.step`).

    Parameters
    ----------
    period : float, optional
        Control period (s); a step longer than it is an overrun. ``None``: no overruns.
    capacity : int
        Number of most recent latencies kept for the percentiles.

    Attributes
    ----------
    count : int
        Steps timed since the last :meth:`reset`.
    overruns : int
        Steps whose latency exceeded ``period``.
    max_ns : int
        Largest latency (ns) since the last reset (over all steps, not only those kept).
    """

    def __init__(self, period: float | None = None, capacity: int = 1 << 16) -> None:
        if period is not None:
            period = as_scalar("period", period, positive=True, unit="s")
        capacity = as_int("capacity", capacity, minimum=1)
        self.period = period
        self._budget_ns = math.inf if period is None else period * 1e9
        self._buf = np.zeros(capacity, dtype=np.int64)
        self.reset()

    def reset(self) -> None:
        """Forget every sample."""
        self.count = 0
        self.overruns = 0
        self.max_ns = 0

    def record(self, ns: int) -> None:
        """Add one latency (ns)."""
        buf = self._buf
        buf[self.count % buf.size] = ns
        self.count += 1
        if ns > self.max_ns:
            self.max_ns = ns
        if ns > self._budget_ns:
            self.overruns += 1

    def latencies(self) -> np.ndarray:
        """Return the latencies kept (s), oldest first, shape ``(min(count, capacity),)``."""
        n, cap = self.count, self._buf.size
        if n <= cap:
            out = self._buf[:n]
        else:
            i = n % cap
            out = np.concatenate([self._buf[i:], self._buf[:i]])
        return out.astype(np.float64) * 1e-9

    def percentile(self, p: float) -> float:
        """Return the ``p``-th percentile of the kept latencies (s); NaN without samples."""
        lat = self.latencies()
        return float(np.percentile(lat, p)) if lat.size else math.nan

    def summary(self) -> dict[str, float | int]:
        """``count``, ``p50_us``, ``p99_us``, ``max_us`` (microseconds) and ``overruns``."""
        return {
            "count": self.count,
            "p50_us": self.percentile(50.0) * 1e6,
            "p99_us": self.percentile(99.0) * 1e6,
            "max_us": self.max_ns * 1e-3,
            "overruns": self.overruns,
        }

    def __repr__(self) -> str:
        s = self.summary()
        return (
            f"TimingStats(count={s['count']}, p50={s['p50_us']:.1f} us, "
            f"p99={s['p99_us']:.1f} us, max={s['max_us']:.1f} us, overruns={s['overruns']})"
        )


class ControlLoop:
    """A controller and its reference, stepped once per control period.

    Parameters
    ----------
    controller : callable
        ``controller(t, q, v, q_d, v_d, a_d) -> tau`` (shape ``(nv,)``, N.m), with the
        optional hooks of :mod:`regressor_ctrl.loop.hooks`.
    trajectory : Trajectory
        ``trajectory(t) -> (q_d, v_d, a_d)`` of dimension ``nv`` (or 3 for a Cartesian
        trajectory, which has a ``frame``).
    nv : int, optional
        Number of joints; default ``controller.nv``.
    safety : SafetyLimits, optional
        The safety layer (limits, watchdog, safe stop); default none (pass-through).
    period : float, optional
        Control period (s), for the overrun count of :attr:`timing`.
    observe_applied : bool
        With a ``safety`` torque limit, call the controller's ``observe_applied_torque``
        with the clipped torque each step returns (default ``True``). ``False``: the
        caller reports the applied torque itself (:func:`~regressor_ctrl.simulation.
        simulate` does, after its actuator model). A driver that clips or measures the
        torque further can call ``controller.observe_applied_torque(tau)`` after
        :meth:`step`: the last report of a period counts.

    Attributes
    ----------
    controller, trajectory, safety
        As given.
    nv : int
        Number of joints.
    timing : TimingStats
        Latency of :meth:`step`.
    fault : Fault or None
        Why the loop is in its safe stop (``None`` while running normally).
    q_d, v_d, a_d : numpy.ndarray
        The reference of the last step.
    tau_cmd : numpy.ndarray, shape (nv,)
        The controller's torque at the last step (the safe-stop torque once stopped).
    saturated_steps : int
        Steps whose command the torque limit clipped.

    Raises
    ------
    InvalidInputError
        ``controller`` not callable, ``trajectory`` without ``dim`` or not callable.
    ShapeError
        A trajectory of the wrong dimension, or limits for another number of joints.
    """

    def __init__(
        self,
        controller: Any,
        trajectory: Any,
        *,
        nv: int | None = None,
        safety: SafetyLimits | None = None,
        period: float | None = None,
        observe_applied: bool = True,
    ) -> None:
        if not callable(controller):
            raise InvalidInputError(
                f"controller must be callable as controller(t, q, v, q_d, v_d, a_d), got "
                f"{type(controller).__name__}"
            )
        if not (hasattr(trajectory, "dim") and callable(trajectory)):
            raise InvalidInputError(
                "trajectory must have a dim attribute and be callable as trajectory(t) -> "
                "(q_d, v_d, a_d); see regressor_ctrl.trajectories.Trajectory"
            )
        if nv is None:
            nv = getattr(controller, "nv", None)
            if nv is None:
                raise InvalidInputError(
                    f"{type(controller).__name__} has no nv: pass ControlLoop(..., nv=...)"
                )
        self.nv = nv = as_int("nv", nv, minimum=1, maximum=MAX_JOINTS)
        self.controller = controller
        self.trajectory = trajectory
        self.traj_hooks = trajectory_hooks(trajectory)
        self.dim = dim = int(trajectory.dim)
        if self.traj_hooks.frame is not None:
            if dim != 3:
                raise ShapeError(
                    "trajectory.dim", (3,), (dim,), hint="a Cartesian trajectory is 3-D"
                )
        elif dim != nv:
            raise ShapeError(
                "trajectory.dim", (nv,), (dim,),
                hint=f"the plant has {nv} joints; give a trajectory with one coordinate per "
                "joint",
            )  # fmt: skip
        if safety is not None:
            if not isinstance(safety, SafetyLimits):
                raise InvalidInputError(
                    f"safety must be a SafetyLimits, got {type(safety).__name__}"
                )
            safety.check_size(nv)
        self.safety = safety
        self.observe_applied = as_flag("observe_applied", observe_applied)
        self.timing = TimingStats(period)
        self.hooks = controller_hooks(controller)
        self._first: tuple | None = None
        self.fault: Fault | None = None
        self.saturated_steps = 0
        self.q_d = self.v_d = self.a_d = np.zeros(dim)
        self.tau_cmd = np.zeros(nv)
        self._reset_state()

    # --- set-up -------------------------------------------------------------------------
    def _reset_state(self) -> None:
        self.fault = None
        self.saturated_steps = 0
        self._q_ok: np.ndarray | None = None
        self._last_meas: tuple[bytes, bytes] | None = None
        self._repeats = 0
        self.timing.reset()

    def reset(self, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reset the controller, the trajectory, the safe stop and the statistics.

        Evaluates the reference at ``t0`` (s) to check its shapes and returns it; the
        first :meth:`step` at ``t0`` reuses it. The hooks are looked up again (after the
        controller's ``reset``).

        Raises
        ------
        ShapeError
            The trajectory does not return three vectors of shape ``(dim,)``.
        """
        hooks = controller_hooks(self.controller)
        if hooks.reset is not None:
            hooks.reset()
        self.hooks = controller_hooks(self.controller)
        if self.traj_hooks.reset is not None:
            self.traj_hooks.reset()
        first = self.trajectory(t0)
        if len(first) != 3:
            raise ShapeError(
                f"trajectory({t0:g})", (3, self.dim), (len(first),),
                hint="return (q_d, v_d, a_d)",
            )  # fmt: skip
        for name, x in zip(("q_d", "v_d", "a_d"), first, strict=True):
            if np.shape(x) != (self.dim,):
                raise ShapeError(f"trajectory({t0:g}) {name}", (self.dim,), np.shape(x))
        self._first = first
        self._t_first = t0
        self._reset_state()
        return first

    @property
    def stopped(self) -> bool:
        """Whether the loop is in its safe stop (until :meth:`reset`)."""
        return self.fault is not None

    # --- the step -----------------------------------------------------------------------
    def _reference(self, t: float) -> tuple:
        first = self._first
        if first is not None:
            self._first = None
            if t == self._t_first:
                return first
        return self.trajectory(t)

    def step(self, t: float, q: Any, v: Any, *, stamp: float | None = None) -> np.ndarray:
        """One control step at time ``t`` (s) from the measured ``q``, ``v`` (``(nv,)``).

        Parameters
        ----------
        t : float
            Loop time (s), increasing.
        q, v : array_like, shape (nv,)
            Measured position (rad) and velocity (rad/s).
        stamp : float, optional
            Time at which the measurement was taken (s, same clock as ``t``), for the
            watchdog's ``max_age``.

        Returns
        -------
        numpy.ndarray, shape (nv,)
            The torque to apply (N.m).

        Raises
        ------
        ShapeError
            The controller returned a torque of the wrong shape (also with a safety layer:
            a programming error, not a fault).
        """
        start = _perf_ns()
        if self.safety is None:
            qd, vd, ad = self._reference(t)
            tau = np.asarray(self.controller(t, q, v, qd, vd, ad), dtype=np.float64)
            if tau.shape != (self.nv,):
                raise self._shape_error(tau)
            self.q_d, self.v_d, self.a_d, self.tau_cmd = qd, vd, ad, tau
            observe = self.traj_hooks.observe
            if observe is not None:
                observe(t, tau)
        else:
            tau = self._safe_step(t, q, v, stamp)
        self.timing.record(_perf_ns() - start)
        return tau

    def _shape_error(self, tau: np.ndarray) -> ShapeError:
        return ShapeError(
            f"{type(self.controller).__name__}(...) torque", (self.nv,), tau.shape,
            hint="a controller returns one torque per joint",
        )  # fmt: skip

    def _safe_step(self, t: float, q: Any, v: Any, stamp: float | None) -> np.ndarray:
        safety = self.safety
        assert safety is not None
        nv = self.nv
        q = as_measurement("q (measured)", q, nv)
        v = as_measurement("v (measured)", v, nv)
        q_finite = bool(np.isfinite(q).all())
        v_finite = bool(np.isfinite(v).all())
        if q_finite:
            self._q_ok = q
        qd, vd, ad = self._reference(t)
        self.q_d, self.v_d, self.a_d = qd, vd, ad
        if self.fault is None:
            fault = self._watch(t, q, v, q_finite, v_finite, stamp)
            if fault is None:
                tau, fault = self._control(t, q, v, qd, vd, ad)
                if fault is None:
                    return tau
            self.fault = fault
        tau = safety.stop_torque(self._q_ok, v if v_finite else None)
        self.tau_cmd = tau
        return tau

    def _watch(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_finite: bool,
        v_finite: bool,
        stamp: float | None,
    ) -> Fault | None:
        safety = self.safety
        assert safety is not None
        if not (q_finite and v_finite):
            bad = np.flatnonzero(~np.isfinite(q) | ~np.isfinite(v)).tolist()
            msg = f"non-finite measurement on joint(s) {bad} at t = {t:.4f} s"
            return Fault(t, "non_finite_measurement", bad, msg)
        if safety.max_age is not None and stamp is not None and t - stamp > safety.max_age:
            return Fault(t, "stale_measurement", [],
                         f"measurement {1e3 * (t - stamp):.2f} ms old at t = {t:.4f} s "
                         f"(max_age {1e3 * safety.max_age:.2f} ms)")  # fmt: skip
        if safety.stale_steps is not None:
            key = (q.tobytes(), v.tobytes())
            self._repeats = self._repeats + 1 if key == self._last_meas else 0
            self._last_meas = key
            if self._repeats > safety.stale_steps:
                return Fault(t, "stale_measurement", [],
                             f"the same measurement {self._repeats + 1} times in a row at "
                             f"t = {t:.4f} s (stale_steps {safety.stale_steps})")  # fmt: skip
        lo, hi = safety.array("position_lower"), safety.array("position_upper")
        if lo is not None or hi is not None:
            out = np.zeros(self.nv, dtype=bool)
            if lo is not None:
                out |= q < lo
            if hi is not None:
                out |= q > hi
            if out.any():
                bad = np.flatnonzero(out).tolist()
                return Fault(t, "position_limit", bad,
                             f"joint(s) {bad} outside their position limits at t = "
                             f"{t:.4f} s: q = {q[bad].tolist()} rad")  # fmt: skip
        vmax = safety.array("velocity_limit")
        if vmax is not None and (np.abs(v) > vmax).any():
            bad = np.flatnonzero(np.abs(v) > vmax).tolist()
            return Fault(t, "velocity_limit", bad,
                         f"joint(s) {bad} above their velocity limits at t = {t:.4f} s: "
                         f"v = {v[bad].tolist()} rad/s")  # fmt: skip
        return None

    def _control(
        self, t: float, q: np.ndarray, v: np.ndarray, qd: Any, vd: Any, ad: Any
    ) -> tuple[np.ndarray, Fault | None]:
        safety = self.safety
        assert safety is not None
        try:
            tau = np.asarray(self.controller(t, q, v, qd, vd, ad), dtype=np.float64)
        except (RegressorCtrlError, np.linalg.LinAlgError, FloatingPointError) as exc:
            return np.zeros(self.nv), Fault(
                t, "controller", [], f"the controller failed at t = {t:.4f} s "
                f"({type(exc).__name__}: {exc})",
            )  # fmt: skip
        if tau.shape != (self.nv,):
            raise self._shape_error(tau)
        if not np.isfinite(tau).all():
            bad = np.flatnonzero(~np.isfinite(tau)).tolist()
            return tau, Fault(t, "controller", bad,
                              f"the controller returned a non-finite torque on joint(s) "
                              f"{bad} at t = {t:.4f} s")  # fmt: skip
        if self.hooks.estimating:
            fault = self._hold_estimate(t)
            if fault is not None:
                return tau, fault
        self.tau_cmd = tau
        observe = self.traj_hooks.observe
        if observe is not None:
            observe(t, tau)
        limit = safety.array("torque_limit")
        if limit is not None:
            if (np.abs(tau) > limit).any():
                self.saturated_steps += 1
                tau = np.clip(tau, -limit, limit)
            applied = self.hooks.observe_applied_torque
            if applied is not None and self.observe_applied:
                applied(tau)  # the saturation rule of adaptive control: no wind-up
        return tau, None

    def _hold_estimate(self, t: float) -> Fault | None:
        safety = self.safety
        assert safety is not None
        a = np.asarray(self.controller.a_hat, dtype=np.float64)
        bounds = safety.bounds_for(a.size)
        if not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a)).tolist()
            return Fault(t, "estimate_bounds", bad,
                         f"non-finite estimate entries {bad} at t = {t:.4f} s")  # fmt: skip
        if bounds is None:
            return None
        lo, hi = bounds
        out = (a < lo) | (a > hi)
        if not out.any():
            return None
        if self.hooks.set_a_hat is None:
            bad = np.flatnonzero(out).tolist()
            return Fault(t, "estimate_bounds", bad,
                         f"estimate entries {bad} left their bounds at t = {t:.4f} s and "
                         f"{type(self.controller).__name__} has no set_a_hat to hold "
                         "them")  # fmt: skip
        self.hooks.set_a_hat(np.clip(a, lo, hi))
        return None

    def __repr__(self) -> str:
        state = "stopped: " + self.fault.kind if self.fault is not None else "running"
        return (
            f"ControlLoop({type(self.controller).__name__}, nv={self.nv}, "
            f"safety={'on' if self.safety is not None else 'off'}, {state})"
        )
