"""Closed-loop simulation: a sampled controller driving a continuous plant.

:func:`simulate` is three parts:

- **set-up** (once): validate the arguments, build the plant (a
  :class:`~regressor_ctrl.protocol.DynamicsModel` is wrapped in an
  :class:`~regressor_ctrl.simulation.RK4Plant`; any
  :class:`~regressor_ctrl.simulation.Plant` is used as it is), the
  :class:`~regressor_ctrl.loop.ControlLoop` and the recorder;
- the **stepper**, which owns one control period ``[t_k, t_{k+1}]``, ``t_k = k dt``
  (``dt = 1 / control_rate``):

  1. measure the plant state (encoder quantization, velocity noise: see
     :class:`~regressor_ctrl.simulation.Imperfections`);
  2. ``tau_cmd = loop.step(t_k, q_meas, v_meas)``: the reference ``trajectory(t_k)``, the
     controller, the trajectory's ``observe`` hook and, if ``safety`` is given, the
     safety layer (:mod:`regressor_ctrl.loop`);
  3. apply delay, actuator gain error and saturation to get ``tau_applied``;
  4. hold ``tau_applied`` (zero-order hold) and integrate the plant over the period
     (``plant.step(tau_applied, dt)``; for the built-in plant ``H(q) a + C(q, v) v + g(q)
     = tau_applied - tau_friction(v)`` by ``plant_rate / control_rate`` fixed RK4 steps,
     see :func:`~regressor_ctrl.simulation.rk4_step`);
- the **recorder**, which stores each control instant's row and builds the
  :class:`~regressor_ctrl.simulation.SimulationLog`.

The plant is any :class:`~regressor_ctrl.protocol.DynamicsModel` with its own TRUE
parameters (a plant carrying a payload the controller does not know is simply another
model, e.g. from :func:`regressor_ctrl.dynamics.add_payload`), or a
:class:`~regressor_ctrl.simulation.Plant` object. A closed-chain model runs on its
reduced model by default (``dynamics="reduced"``) or on Pinocchio's constraint
dynamics of the closed tree (``dynamics="constraint"``: the model is replaced by
``plant.constraint_plant()``, see
:meth:`regressor_ctrl.closed_chain.ClosedChainModel.constraint_plant`).

**Faults** end the same way wherever they arise: the run stops with
:class:`~regressor_ctrl.exceptions.SimulationDivergedError` naming the time, the joints
and the ``cause`` (``"measurement"``, ``"controller"``, ``"plant"``, ``"speed"``), the
finite log recorded before the fault as its ``log``, and the original exception (if
any) as its ``__cause__``. Checked: the measurement (without a safety layer, whose
watchdog handles it), the controller's torque and estimate, every failure of the control
step on a non-finite value, every failure of the plant's dynamics (including a NaN or
an overflow inside an RK4 step), and the state after every RK4 step (after every period
for another :class:`Plant`: a non-finite value or a speed above ``max_velocity``). So a
log never holds NaN.
"""

from __future__ import annotations

import math
import sys
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._validation import (
    as_choice,
    as_flag,
    as_real_array,
    as_scalar,
    as_seed,
    as_vector,
    check_callable,
)
from ..dynamics.inertial import check_mass_matrix
from ..exceptions import (
    InvalidInputError,
    ModelError,
    NonFiniteError,
    SimulationDivergedError,
)
from ..loop import ControlLoop, SafetyLimits
from .diagnostics import diagnose, estimate_growth, saturated_samples, warn_diagnostics
from .imperfections import Imperfections
from .limits import RunLimits
from .log import SimulationLog
from .plant import (
    _DYNAMICS_FAULTS,
    Friction,
    Plant,
    RK4Plant,
    _dynamics_failure,
    default_plant_rate,
    steps_per_period,
)
from .stiction import StickSlipFriction
from .units import linear_coordinates

if TYPE_CHECKING:  # annotations only
    from ..protocol import DynamicsModel
    from ..trajectories import CartesianTrajectory, Trajectory

__all__ = ["simulate"]


def _describe(obj: Any) -> str:
    text = repr(obj)
    return text if len(text) <= 200 else text[:197] + "..."


def _build_plant(
    plant: Any,
    trajectory: Any,
    duration: float,
    dynamics: str,
    control_rate: float,
    plant_rate: float | None,
    friction: Friction | StickSlipFriction | None,
    max_velocity: float,
) -> tuple[Any, Any, float]:
    """Return ``(plant, model, plant_rate)``: the Plant to step and the model it simulates."""
    as_choice("dynamics", dynamics, ("reduced", "constraint"))
    if not hasattr(plant, "forward_dynamics") and isinstance(plant, Plant):
        if dynamics != "reduced":
            raise InvalidInputError(
                "dynamics='constraint' selects the built-in plant of a closed-chain model; "
                f"{type(plant).__name__} is a Plant already: leave dynamics at 'reduced'"
            )
        if plant_rate is not None:
            raise InvalidInputError(
                f"plant_rate is for the built-in RK4 plant; {type(plant).__name__} "
                "integrates at its own rate: leave plant_rate=None"
            )
        if friction is not None:
            raise InvalidInputError(
                "Imperfections with friction (viscous, coulomb, static_friction) act inside "
                f"the plant: build {type(plant).__name__} with that friction and leave it "
                "out of the imperfections (see regressor_ctrl.simulation.Friction)"
            )
        model = getattr(plant, "model", plant)
        return plant, model, float(getattr(plant, "rate", math.nan))
    for attr in ("nv", "forward_dynamics"):
        if not hasattr(plant, attr):
            raise ModelError(
                f"plant {type(plant).__name__} has no {attr!r}; a plant must satisfy "
                "regressor_ctrl.protocol.DynamicsModel or regressor_ctrl.simulation.Plant"
            )
    if dynamics == "constraint":
        make_plant = getattr(plant, "constraint_plant", None)
        if make_plant is None:
            raise ModelError(
                f"{type(plant).__name__} has no constraint-dynamics path (constraint_plant); "
                "dynamics='constraint' needs a closed-chain model loaded from a URDF with "
                "<loop_closure> elements (e.g. ClosedChainModel.from_urdf(MIT_ARM_URDF)); use "
                "dynamics='reduced' for other models"
            )
        plant = make_plant()
    if plant_rate is None:
        rate = default_plant_rate(plant, control_rate, trajectory, duration, friction=friction)
    else:
        rate = as_scalar("plant_rate", plant_rate, positive=True, unit="Hz")
    steps_per_period(1.0 / control_rate, rate)  # the rate check, before anything runs
    rk4 = RK4Plant(plant, rate, friction=friction, max_velocity=max_velocity)
    return rk4, plant, rate


class _Recorder:
    """Preallocated rows of one run; :meth:`build` makes the :class:`SimulationLog`."""

    def __init__(self, n_rows: int, dt: float, nv: int, dim: int, cartesian: bool,
                 rate_of: Any) -> None:  # fmt: skip
        self.T = np.arange(n_rows) * dt
        self.Q, self.V = np.empty((n_rows, nv)), np.empty((n_rows, nv))
        self.QM, self.VM = np.empty((n_rows, nv)), np.empty((n_rows, nv))
        self.QD, self.VD = np.empty((n_rows, dim)), np.empty((n_rows, dim))
        self.AD = np.empty((n_rows, dim))
        self.TC, self.TA = np.empty((n_rows, nv)), np.empty((n_rows, nv))
        self.X = np.empty((n_rows, 3)) if cartesian else None
        self.A_hat: np.ndarray | None = None
        self.S: np.ndarray | None = None
        self.rates = np.empty(n_rows) if rate_of is not None else None
        self.n_rows, self.nv = n_rows, nv

    def a_hat(self, k: int, a: np.ndarray) -> None:
        if self.A_hat is None:
            self.A_hat = np.empty((self.n_rows, a.size))
        self.A_hat[k] = a

    def s(self, k: int, s: np.ndarray) -> None:
        if self.S is None:
            self.S = np.empty((self.n_rows, self.nv))
        self.S[k] = s

    def build(
        self, n: int, torque_limit: np.ndarray | None = None, **meta: Any
    ) -> SimulationLog:
        """Return the log of the first ``n`` rows (``meta``: the log's other fields).

        The flags of :mod:`~regressor_ctrl.simulation.diagnostics` go to ``extras``:
        ``"saturated"`` (with a ``torque_limit``) and ``"estimate_growth"``.
        """
        extras = {} if self.rates is None else {"time_scale_rate": self.rates[:n]}
        A_hat, S, X = self.A_hat, self.S, self.X
        if torque_limit is not None:
            extras["saturated"] = saturated_samples(self.TA[:n], torque_limit)
        if A_hat is not None:
            growth = estimate_growth(A_hat[:n], meta.get("a_true"))
            if growth is not None:
                extras["estimate_growth"] = growth
        return SimulationLog(
            t=self.T[:n], q=self.Q[:n], v=self.V[:n], q_d=self.QD[:n], v_d=self.VD[:n],
            a_d=self.AD[:n], tau_cmd=self.TC[:n], tau_applied=self.TA[:n],
            a_hat=None if A_hat is None else A_hat[:n], s=None if S is None else S[:n],
            q_meas=self.QM[:n], v_meas=self.VM[:n], x=None if X is None else X[:n],
            extras=extras, **meta,
        )  # fmt: skip


def simulate(
    plant: DynamicsModel | Plant,
    controller: Callable[..., np.ndarray],
    trajectory: Trajectory | CartesianTrajectory,
    duration: float,
    *,
    control_rate: float = 200.0,
    plant_rate: float | None = None,
    imperfections: Imperfections | None = None,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    seed: int = 0,
    progress: bool = False,
    callback: Callable[..., Any] | None = None,
    dynamics: Literal["reduced", "constraint"] = "reduced",
    a_true: np.ndarray | Literal["auto"] | None = "auto",
    max_velocity: float = 1e3,
    safety: SafetyLimits | None = None,
    limits: RunLimits | None = None,
) -> SimulationLog:
    """Simulate ``controller`` tracking ``trajectory`` on ``plant`` (see the module docstring).

    Parameters
    ----------
    plant : DynamicsModel or Plant
        The true system (its own parameters); ``nq == nv`` required. A model is
        integrated by the built-in :class:`~regressor_ctrl.simulation.RK4Plant`; a
        :class:`~regressor_ctrl.simulation.Plant` object (e.g. another physics engine)
        is stepped once per control period as it is.
    controller : callable
        ``controller(t, q, v, q_d, v_d, a_d) -> tau`` (shape ``(nv,)``, N.m), with the
        optional hooks of :mod:`regressor_ctrl.loop.hooks` (``reset()``, ``a_hat``,
        ``parameter_names``, ``s``, ``parameterization``).
    trajectory : Trajectory
        ``trajectory(t) -> (q_d, v_d, a_d)`` of dimension ``nv``, or a Cartesian trajectory
        (dimension 3 with a ``frame``; the plant must then be a KinematicModel). Its
        ``reset()`` is called first when it has one.
    duration : float
        Simulated time (s), ``> 0``. The run ends at the last control instant
        ``t <= duration`` (up to 1e-9 relative).
    control_rate : float, optional
        Controller rate (Hz); default 200 (the paper's).
    plant_rate : float, optional
        Integration rate of the built-in plant (Hz), an integer multiple of
        ``control_rate``. Default: chosen at start-up by the accuracy rule of
        :func:`~regressor_ctrl.simulation.plant.default_plant_rate` (step doubling along
        the desired motion, the smallest rate keeping the integration error of the run
        under 1e-9 rad, at most 16x the control rate; 10x for a Cartesian trajectory).
        Not for a :class:`Plant` object.
    imperfections : Imperfections, optional
        Actuator, friction and sensor imperfections; default none (ideal). Friction acts
        inside the plant: with a :class:`Plant` object give it to the plant instead.
    q0, v0 : array_like, shape (nv,), optional
        Initial state; default the trajectory's ``q_d(0), v_d(0)`` (joint space). A
        Cartesian trajectory needs ``q0``; ``v0`` defaults to zero then.
    seed : int, optional
        Seed of the measurement noise when ``imperfections.seed`` is ``None``.
    progress : bool, optional
        Print the progress to stderr every 10 %.
    callback : callable, optional
        Called after each control step as ``callback(t, q, v, q_d=..., tau=...)`` with the
        true state, the desired joint position (``None`` for a Cartesian trajectory, which
        passes ``x_d=...`` too) and the applied torque. Its return value is ignored.
    dynamics : {"reduced", "constraint"}, optional
        Integrate ``plant.forward_dynamics`` (default) or, for a closed-chain model, the
        closed tree's constraint dynamics (``plant.constraint_plant()``).
    a_true : array_like, "auto" or None, optional
        True value of the controller's estimated vector, stored in the log. ``"auto"``
        (default) computes it as ``controller.parameterization.coordinates_of(
        plant.parameters)`` when the controller has a parameterisation of a model with as
        many parameters as the plant; otherwise the log has none.
    max_velocity : float, optional
        Divergence bound on ``|v_i|`` (rad/s or m/s); default 1e3.
    safety : SafetyLimits, optional
        Run the loop's safety layer (:class:`regressor_ctrl.loop.SafetyLimits`: limits,
        watchdog, safe stop) as on hardware; default none (the controller's torque as is).
    limits : RunLimits, optional
        Caps on the memory of the log and the number of RK4 steps, checked before the run
        starts (:mod:`regressor_ctrl.simulation.limits`; default 2 GiB and 1e9 steps).

    Returns
    -------
    SimulationLog
        ``N = floor(duration * control_rate) + 1`` rows. Its ``extras`` flag the samples
        at the torque limit (``"saturated"``, ``(N, nv)`` bool, with a torque limit) and
        the growth of the estimates (``"estimate_growth"``, ``(N,)``), see
        :mod:`~regressor_ctrl.simulation.diagnostics`.

    Warns
    -----
    SaturationWarning
        The torque limit was active in more than 5 % of the samples.
    EstimateGrowthWarning
        The estimates grew beyond 10x their scale (true values, else initial estimates).

    Raises
    ------
    InvalidInputError
        Non-positive ``duration`` or rates, ``plant_rate`` not an integer multiple of
        ``control_rate``, missing ``q0`` for a Cartesian trajectory, bad imperfections,
        a ``seed`` that is not a non-negative integer, a non-callable ``callback``.
    RunTooLargeError
        The log would take more memory, or the plant more RK4 steps, than ``limits``
        allow (the message gives the estimate).
    ShapeError
        Trajectory of the wrong dimension, controller output or initial state of the
        wrong shape.
    ModelError
        The plant is not a model the simulator can integrate.
    SingularMassMatrixError
        The plant's mass matrix at the initial state is singular (bodies without mass or
        inertial data, named in the message).
    SimulationDivergedError
        Any fault inside the loop: a non-finite measurement, torque or estimate, the
        control step failing on a non-finite value, a failure or a non-finite result of
        the plant's dynamics (NaN, overflow inside an RK4 step), a speed above
        ``max_velocity``; with ``time``, ``joints`` and ``cause`` (see the module
        docstring); its attribute ``log`` holds the (finite) :class:`SimulationLog` of
        the control instants before it, for inspection (``None`` if it failed at the
        first one).
    """
    # --- set-up: times, imperfections, plant ----------------------------------------
    if not (hasattr(plant, "nv") or isinstance(plant, Plant)):
        raise ModelError(
            f"plant {type(plant).__name__} has no 'nv'; a plant must satisfy "
            "regressor_ctrl.protocol.DynamicsModel or regressor_ctrl.simulation.Plant"
        )
    if not callable(controller):
        raise InvalidInputError(
            f"controller must be callable as controller(t, q, v, q_d, v_d, a_d), got "
            f"{type(controller).__name__}"
        )
    duration = as_scalar("duration", duration, positive=True, unit="s")
    control_rate = as_scalar("control_rate", control_rate, positive=True, unit="Hz")
    seed = as_seed("seed", seed)
    progress = as_flag("progress", progress)
    if callback is not None:
        check_callable("callback", callback, "callback(t, q, v, q_d=..., tau=...)")
    limits = RunLimits() if limits is None else limits
    if not isinstance(limits, RunLimits):
        raise InvalidInputError(f"limits must be a RunLimits, got {type(limits).__name__}")
    dt = 1.0 / control_rate
    n_periods = math.floor(duration * control_rate * (1.0 + 1e-9))
    max_velocity = as_scalar("max_velocity", max_velocity, positive=True, unit="rad/s or m/s")
    imp = Imperfections() if imperfections is None else imperfections
    if not isinstance(imp, Imperfections):
        raise InvalidInputError(
            f"imperfections must be an Imperfections instance, got {type(imp).__name__}"
        )
    if n_periods < 1:
        raise InvalidInputError(
            f"duration ({duration:g} s) is shorter than one control period ({dt:g} s)"
        )
    nv = int(plant.nv)
    res = imp.resolve(nv)
    # the applied torque is reported below, after the actuator model (observe_applied)
    loop = ControlLoop(
        controller, trajectory, nv=nv, safety=safety, period=dt, observe_applied=False
    )
    friction = Friction.from_imperfections(imp, nv)
    stepped, model, rate = _build_plant(
        plant, trajectory, duration, dynamics, control_rate, plant_rate, friction, max_velocity
    )
    n_rows = n_periods + 1
    limits.check(
        rows=n_rows, duration=duration, control_rate=control_rate,
        row_bytes=_row_bytes(controller, nv, loop, cartesian=loop.traj_hooks.frame is not None,
                             saturation=res.torque_limit is not None),
        steps_per_period=stepped.substeps(dt) if isinstance(stepped, RK4Plant) else None,
    )  # fmt: skip

    # --- the loop (controller side) and the trajectory --------------------------------
    frame = loop.traj_hooks.frame
    cartesian = frame is not None
    if cartesian:
        if not hasattr(model, "frame_position"):
            raise ModelError(
                f"a Cartesian trajectory for frame {frame!r} needs a plant with "
                "frame_position (regressor_ctrl.protocol.KinematicModel)"
            )
        if q0 is None:
            raise InvalidInputError(
                "a Cartesian trajectory does not define the joint configuration: pass q0"
            )
        model.frame_position(as_vector("q0", q0, nv), frame)  # checks the frame name
    declare = loop.hooks.declare_imperfections
    if declare is not None:  # the simulated sensors and actuators (robust adaptation)
        declare(
            velocity_noise_std=res.velocity_noise_std,
            encoder_resolution=res.encoder_resolution,
            torque_limit=res.torque_limit,
        )
    first = loop.reset()  # controller.reset(), trajectory.reset(), trajectory(0) checked
    q = np.array(first[0], dtype=np.float64) if q0 is None else as_vector("q0", q0, nv).copy()
    if v0 is None:
        v = np.zeros(nv) if cartesian else np.array(first[1], dtype=np.float64)
    else:
        v = as_vector("v0", v0, nv).copy()
    mass_matrix = getattr(model, "mass_matrix", None)
    if callable(mass_matrix):  # a plant without inertia cannot be integrated at all
        check_mass_matrix(
            model,
            mass_matrix(q),
            what=f"plant {getattr(model, 'name', type(model).__name__)!r}",
            fix="give those links <inertial> data, or simulate a plant that has masses "
            "and use this model only as the controller's structure",
        )
    stepped.reset(q, v)
    rng = np.random.default_rng(seed if imp.seed is None else imp.seed)
    a_true_value = _resolve_a_true(a_true, controller, model)

    # --- the recorder -------------------------------------------------------------------
    rate_of = loop.traj_hooks.rate
    rec = _Recorder(n_rows, dt, nv, loop.dim, cartesian, rate_of)
    hooks = loop.hooks
    joint_names = getattr(model, "joint_names", None)

    def build(n: int) -> SimulationLog:
        names = None
        if rec.A_hat is not None:
            pn = getattr(controller, "parameter_names", None)
            names = None if pn is None else [str(x) for x in pn]
        linear = linear_coordinates(model)
        return rec.build(
            n, torque_limit=res.torque_limit, parameter_names=names,
            a_true=a_true_value if rec.A_hat is not None else None, frame=frame,
            joint_names=None if joint_names is None else [str(x) for x in joint_names],
            linear_joints=linear if linear.any() else None,
            control_rate=control_rate, plant_rate=rate,
            metadata={
                "plant": _describe(model), "controller": _describe(controller),
                "trajectory": _describe(trajectory), "imperfections": _describe(imp),
                "dynamics": dynamics,
            },
        )  # fmt: skip

    def diverged(error: SimulationDivergedError, n: int) -> SimulationDivergedError:
        """Attach the log of the ``n`` rows recorded before the divergence."""
        error.log = build(n) if n > 0 else None  # type: ignore[attr-defined]
        return error

    # --- the stepper: one control period per iteration --------------------------------
    delay = res.delay_steps
    pending: deque[np.ndarray] = deque()
    zero_tau = np.zeros(nv)
    next_report = 0.1
    check_state = not isinstance(stepped, RK4Plant)  # RK4Plant checks every RK4 step
    vmax2 = max_velocity * max_velocity
    T, Q, V, QM, VM = rec.T, rec.Q, rec.V, rec.QM, rec.VM
    QD, VD, AD, TC, TA, X = rec.QD, rec.VD, rec.AD, rec.TC, rec.TA, rec.X
    step_loop, measure, actuate = loop.step, res.measure, res.actuate
    observe_applied = loop.hooks.observe_applied_torque
    step_plant = stepped.step
    check_measurement = safety is None  # else the safety layer's watchdog handles it
    for k in range(n_rows):
        t = T[k]
        qm, vm = measure(q, v, rng)
        # fast test (NaN fails it; an overflow of the squares falls to the exact test)
        if check_measurement and not math.isfinite(qm @ qm + vm @ vm):
            bad = ~np.isfinite(qm) | ~np.isfinite(vm)
            if bad.any():
                raise diverged(SimulationDivergedError(
                    float(t), np.flatnonzero(bad).tolist(),
                    "the measurement is not finite (NaN or inf from the sensor model)",
                    cause="measurement",
                ), k)  # fmt: skip
        try:
            tau = step_loop(t, qm, vm)
        except (NonFiniteError, ArithmeticError) as exc:
            joints = getattr(exc, "indices", None) or range(nv)
            raise diverged(SimulationDivergedError(
                float(t), sorted({i for i in joints if 0 <= i < nv}) or range(nv),
                f"the control step failed on a non-finite value ({type(exc).__name__}: "
                f"{exc})", cause="controller",
            ), k) from exc  # fmt: skip
        if not np.all(np.isfinite(tau)):
            raise diverged(SimulationDivergedError(
                float(t), np.flatnonzero(~np.isfinite(tau)).tolist(),
                "the controller returned a non-finite torque", cause="controller",
            ), k)  # fmt: skip
        if delay:
            pending.append(tau)
            tau_eff = pending.popleft() if len(pending) > delay else zero_tau
        else:
            tau_eff = tau
        tau_app = actuate(tau_eff)
        if observe_applied is not None:
            observe_applied(tau_app)

        qd = loop.q_d
        Q[k], V[k], QM[k], VM[k] = q, v, qm, vm
        QD[k], VD[k], AD[k] = qd, loop.v_d, loop.a_d
        TC[k], TA[k] = tau, tau_app
        if X is not None:
            X[k] = model.frame_position(q, frame)
        if hooks.estimating:
            a_hat = np.asarray(controller.a_hat, dtype=np.float64)  # type: ignore[attr-defined]
            if not math.isfinite(a_hat @ a_hat) and not np.all(np.isfinite(a_hat)):
                raise diverged(SimulationDivergedError(
                    float(t), [],
                    "the controller's estimate a_hat is not finite at entry "
                    f"[{', '.join(map(str, np.flatnonzero(~np.isfinite(a_hat))))}]",
                    cause="controller",
                ), k)  # fmt: skip
            rec.a_hat(k, a_hat)
        if hooks.sliding:
            rec.s(k, controller.s)  # type: ignore[attr-defined]
        if rate_of is not None:
            rec.rates[k] = rate_of(t)  # type: ignore[index]
        if callback is not None:
            if cartesian:
                callback(float(t), q, v, q_d=None, x_d=qd, tau=tau_app)
            else:
                callback(float(t), q, v, q_d=qd, tau=tau_app)
        if progress and k >= next_report * (n_rows - 1):
            print(f"simulate: {100 * k / (n_rows - 1):3.0f}% (t = {t:.3f} s of "
                  f"{T[-1]:.3f} s)", file=sys.stderr)  # fmt: skip
            next_report += 0.1
        if k == n_rows - 1:
            break
        try:
            q, v = step_plant(tau_app, dt)
        except SimulationDivergedError as exc:
            raise diverged(exc, k + 1) from exc.__cause__
        except _DYNAMICS_FAULTS as exc:  # another Plant's failure (RK4Plant wraps its own)
            raise diverged(_dynamics_failure(exc, float(t), nv), k + 1) from exc
        if check_state and not (v @ v < vmax2 and math.isfinite(q.sum())):
            bad = ~np.isfinite(q) | ~np.isfinite(v) | (np.abs(v) >= max_velocity)
            if bad.any():
                what = (
                    "non-finite state"
                    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)))
                    else f"speed above max_velocity = {max_velocity:g}"
                )
                cause = "plant" if what == "non-finite state" else "speed"
                raise diverged(SimulationDivergedError(
                    float(T[k + 1]), np.flatnonzero(bad).tolist(), what, cause=cause,
                ), k + 1)  # fmt: skip

    log = build(n_rows)
    # saturation, estimate growth: one warning each (the advice knows the robust rules)
    robust = getattr(getattr(controller, "options", None), "robust", None)
    warn_diagnostics(diagnose(log, robust=robust if isinstance(robust, bool) else None))
    return log


def _row_bytes(
    controller: Any, nv: int, loop: ControlLoop, *, cartesian: bool, saturation: bool
) -> int:
    """Bytes the log holds per control instant (see :mod:`.limits`).

    float64 columns: time, ``6 nv`` (true and measured ``q``, ``v``, both torques),
    ``3 dim`` (desired motion), 3 (frame position), ``m`` and 1 (estimate and its growth
    flag), ``nv`` (sliding variable), 1 (time-scaling rate); plus the ``(nv,)`` bool
    saturation flags with a torque limit.
    """
    a_hat = getattr(controller, "a_hat", None)
    m = int(np.size(a_hat)) if a_hat is not None else 0
    sliding = getattr(controller, "s", None) is not None
    columns = (
        1 + 6 * nv + 3 * loop.dim + (3 if cartesian else 0) + (m + 1 if m else 0)
        + (nv if sliding else 0) + (1 if loop.traj_hooks.rate is not None else 0)
    )  # fmt: skip
    return 8 * columns + (nv if saturation else 0)


def _resolve_a_true(a_true: Any, controller: Any, plant: Any) -> np.ndarray | None:
    if a_true is None:
        return None
    if isinstance(a_true, str):
        if a_true != "auto":
            raise InvalidInputError(f"a_true must be an array, 'auto' or None, got {a_true!r}")
        param = getattr(controller, "parameterization", None)
        coords = getattr(param, "coordinates_of", None)
        model = getattr(param, "model", None)
        pi = getattr(plant, "parameters", None)
        if coords is None or model is None or pi is None:
            return None
        if np.size(pi) != int(getattr(model, "n_params", -1)):
            return None
        return np.asarray(coords(np.asarray(pi, dtype=np.float64)), dtype=np.float64).copy()
    arr = as_real_array("a_true", a_true, ("m",)).ravel()
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError("a_true must be finite")
    return arr
