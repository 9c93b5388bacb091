"""Closed-loop simulation: a sampled controller driving a continuous plant.

:func:`simulate` runs, for ``k = 0 .. N-1`` with ``t_k = k dt`` (``dt = 1 / control_rate``):

1. measure the plant state (encoder quantization, velocity noise: see
   :class:`~regressor_ctrl.simulation.Imperfections`);
2. evaluate the trajectory ``(q_d, v_d, a_d) = trajectory(t_k)``;
3. call the controller ``tau_cmd = controller(t_k, q_meas, v_meas, q_d, v_d, a_d)``; a
   trajectory with an ``observe(t, tau)`` method (e.g.
   :class:`~regressor_ctrl.trajectories.TimeScaledTrajectory`) is then told the command;
4. apply delay, actuator gain error and saturation to get ``tau_applied``;
5. hold ``tau_applied`` (zero-order hold) and integrate the plant
   ``H(q) a + C(q, v) v + g(q) = tau_applied - tau_friction(v)`` over ``[t_k, t_{k+1}]``
   with ``plant_rate / control_rate`` fixed RK4 steps (see
   :func:`~regressor_ctrl.simulation.rk4_step`).

The plant is any :class:`~regressor_ctrl.protocol.DynamicsModel` with its own TRUE
parameters (a plant carrying a payload the controller does not know is simply another
model, e.g. from :func:`regressor_ctrl.dynamics.add_payload`). A closed-chain plant runs on
its reduced model by default (``dynamics="reduced"``) or on Pinocchio's constraint
dynamics of the closed tree (``dynamics="constraint"``: the plant is replaced by
``plant.constraint_plant()``, see
:meth:`regressor_ctrl.closed_chain.ClosedChainModel.constraint_plant`).

After every RK4 step the state is checked: a non-finite value or a speed above
``max_velocity`` stops the run with :class:`~regressor_ctrl.exceptions.SimulationDivergedError`
naming the time and the joints, so a log never holds NaN.
"""

from __future__ import annotations

import math
import sys
from collections import deque
from collections.abc import Callable
from typing import Any, Literal

import numpy as np

from .._validation import as_vector
from ..dynamics.coordinates import require_vector_configuration
from ..exceptions import (
    InvalidInputError,
    ModelError,
    ShapeError,
    SimulationDivergedError,
)
from ..trajectories.cartesian import is_cartesian
from .imperfections import Imperfections
from .integrator import rk4_step
from .log import SimulationLog

__all__ = ["simulate"]


def _positive(name: str, x: Any) -> float:
    try:
        val = float(x)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a positive number, got {x!r}") from None
    if not (math.isfinite(val) and val > 0):
        raise InvalidInputError(f"{name} must be a positive finite number, got {x!r}")
    return val


def _steps_per_period(control_rate: float, plant_rate: float | None) -> tuple[float, int]:
    plant_rate = (
        10.0 * control_rate if plant_rate is None else _positive("plant_rate", plant_rate)
    )
    ratio = plant_rate / control_rate
    m = round(ratio)
    if m < 1 or abs(ratio - m) > 1e-9 * ratio:
        lower = max(1, math.floor(ratio)) * control_rate
        raise InvalidInputError(
            f"plant_rate ({plant_rate:g} Hz) must be an integer multiple of control_rate "
            f"({control_rate:g} Hz), so that the plant step 1/plant_rate divides the control "
            f"period 1/control_rate; got a ratio of {ratio:g} (try plant_rate={lower:g} or "
            f"{math.ceil(ratio) * control_rate:g})"
        )
    return plant_rate, m


def _describe(obj: Any) -> str:
    text = repr(obj)
    return text if len(text) <= 200 else text[:197] + "..."


def simulate(
    plant: Any,
    controller: Callable[..., np.ndarray],
    trajectory: Any,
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
) -> SimulationLog:
    """Simulate ``controller`` tracking ``trajectory`` on ``plant`` (see the module docstring).

    Parameters
    ----------
    plant : DynamicsModel
        The true system (its own parameters); ``nq == nv`` required.
    controller : callable
        ``controller(t, q, v, q_d, v_d, a_d) -> tau`` (shape ``(nv,)``, N.m), with optional
        ``reset()`` (called first) and attributes ``a_hat``, ``parameter_names``, ``s``
        (logged when present).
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
        Integration rate (Hz), an integer multiple of ``control_rate``; default
        ``10 * control_rate``.
    imperfections : Imperfections, optional
        Actuator, friction and sensor imperfections; default none (ideal).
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

    Returns
    -------
    SimulationLog
        ``N = floor(duration * control_rate) + 1`` rows.

    Raises
    ------
    InvalidInputError
        Non-positive ``duration`` or rates, ``plant_rate`` not an integer multiple of
        ``control_rate``, missing ``q0`` for a Cartesian trajectory, bad imperfections.
    ShapeError
        Trajectory of the wrong dimension, controller output or initial state of the
        wrong shape.
    ModelError
        The plant is not a model the simulator can integrate.
    SimulationDivergedError
        Non-finite state or torque, a speed above ``max_velocity`` or a failure of the
        plant's dynamics, with ``time`` and ``joints``; its attribute ``log`` holds the
        (finite) :class:`SimulationLog` of the control instants before it, for
        inspection (``None`` if it failed at the first one).
    """
    # --- plant ----------------------------------------------------------------------
    for attr in ("nv", "forward_dynamics"):
        if not hasattr(plant, attr):
            raise ModelError(
                f"plant {type(plant).__name__} has no {attr!r}; a plant must satisfy "
                "regressor_ctrl.protocol.DynamicsModel"
            )
    if dynamics == "constraint":
        make_plant = getattr(plant, "constraint_plant", None)
        if make_plant is None:
            raise ModelError(
                f"{type(plant).__name__} has no constraint-dynamics path (constraint_plant); "
                "dynamics='constraint' needs a closed-chain model loaded from a URDF with "
                "<loop_closure> elements (e.g. RobotModel.from_urdf(MIT_ARM_URDF)); use "
                "dynamics='reduced' for other models"
            )
        plant = make_plant()
    elif dynamics != "reduced":
        raise InvalidInputError(
            f"dynamics must be 'reduced' or 'constraint', got {dynamics!r}"
        )
    nv = int(plant.nv)
    if int(getattr(plant, "nq", nv)) != nv:
        require_vector_configuration(
            plant, "the simulator (it integrates q_dot = v) and the controllers"
        )
    if not callable(controller):
        raise InvalidInputError(
            f"controller must be callable as controller(t, q, v, q_d, v_d, a_d), got "
            f"{type(controller).__name__}"
        )

    # --- times ----------------------------------------------------------------------
    duration = _positive("duration", duration)
    control_rate = _positive("control_rate", control_rate)
    plant_rate, substeps = _steps_per_period(control_rate, plant_rate)
    dt = 1.0 / control_rate
    h = dt / substeps
    n_periods = math.floor(duration * control_rate * (1.0 + 1e-9))
    if n_periods < 1:
        raise InvalidInputError(
            f"duration ({duration:g} s) is shorter than one control period ({dt:g} s)"
        )
    n_rows = n_periods + 1
    max_velocity = _positive("max_velocity", max_velocity)
    vmax2 = max_velocity * max_velocity

    # --- trajectory -----------------------------------------------------------------
    cartesian = is_cartesian(trajectory)
    if not (hasattr(trajectory, "dim") and callable(trajectory)):
        raise InvalidInputError(
            "trajectory must have a dim attribute and be callable as trajectory(t) -> "
            "(q_d, v_d, a_d); see regressor_ctrl.trajectories.Trajectory"
        )
    dim = int(trajectory.dim)
    frame = trajectory.frame if cartesian else None
    if cartesian:
        if dim != 3:
            raise ShapeError(
                "trajectory.dim", (3,), (dim,), hint="a Cartesian trajectory is 3-D"
            )
        if not hasattr(plant, "frame_position"):
            raise ModelError(
                f"a Cartesian trajectory for frame {frame!r} needs a plant with "
                "frame_position (regressor_ctrl.protocol.KinematicModel)"
            )
        if q0 is None:
            raise InvalidInputError(
                "a Cartesian trajectory does not define the joint configuration: pass q0"
            )
        plant.frame_position(as_vector("q0", q0, nv), frame)  # checks the frame name
    elif dim != nv:
        raise ShapeError(
            "trajectory.dim", (nv,), (dim,),
            hint=f"the plant has {nv} joints; give a trajectory with one coordinate per joint",
        )  # fmt: skip
    if hasattr(trajectory, "reset"):
        trajectory.reset()
    first = trajectory(0.0)
    if len(first) != 3:
        raise ShapeError(
            "trajectory(0)", (3, dim), (len(first),), hint="return (q_d, v_d, a_d)"
        )
    for name, x in zip(("q_d", "v_d", "a_d"), first, strict=True):
        if np.shape(x) != (dim,):
            raise ShapeError(f"trajectory(0) {name}", (dim,), np.shape(x))
    observe = getattr(trajectory, "observe", None)
    rate_of = getattr(trajectory, "rate", None) if observe is not None else None

    # --- initial state --------------------------------------------------------------
    q = np.array(first[0], dtype=np.float64) if q0 is None else as_vector("q0", q0, nv).copy()
    if v0 is None:
        v = np.zeros(nv) if cartesian else np.array(first[1], dtype=np.float64)
    else:
        v = as_vector("v0", v0, nv).copy()

    # --- imperfections, controller state --------------------------------------------
    imp = Imperfections() if imperfections is None else imperfections
    if not isinstance(imp, Imperfections):
        raise InvalidInputError(
            f"imperfections must be an Imperfections instance, got {type(imp).__name__}"
        )
    res = imp.resolve(nv)
    rng = np.random.default_rng(seed if imp.seed is None else imp.seed)
    if hasattr(controller, "reset"):
        controller.reset()
    a_true_value = _resolve_a_true(a_true, controller, plant)

    # --- storage ----------------------------------------------------------------------
    T = np.arange(n_rows) * dt
    Q, V = np.empty((n_rows, nv)), np.empty((n_rows, nv))
    QM, VM = np.empty((n_rows, nv)), np.empty((n_rows, nv))
    QD, VD, AD = np.empty((n_rows, dim)), np.empty((n_rows, dim)), np.empty((n_rows, dim))
    TC, TA = np.empty((n_rows, nv)), np.empty((n_rows, nv))
    X = np.empty((n_rows, 3)) if cartesian else None
    A_hat: np.ndarray | None = None
    S: np.ndarray | None = None
    rates = np.empty(n_rows) if rate_of is not None else None
    has_a_hat = getattr(controller, "a_hat", None) is not None
    has_s = getattr(controller, "s", None) is not None

    fd = plant.forward_dynamics
    friction = res.friction if res.has_friction else None
    delay = res.delay_steps
    pending: deque[np.ndarray] = deque()
    zero_tau = np.zeros(nv)
    next_report = 0.1
    tau_app = zero_tau

    def accel(qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
        return fd(qs, vs, tau_app)

    def accel_friction(qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
        return fd(qs, vs, tau_app - friction(vs))  # type: ignore[misc]

    f = accel if friction is None else accel_friction

    def build(n: int) -> SimulationLog:
        """Return the log of the first ``n`` rows."""
        names = None
        if A_hat is not None:
            pn = getattr(controller, "parameter_names", None)
            names = None if pn is None else [str(x) for x in pn]
        joint_names = getattr(plant, "joint_names", None)
        extras = {} if rates is None else {"time_scale_rate": rates[:n]}
        return SimulationLog(
            t=T[:n], q=Q[:n], v=V[:n], q_d=QD[:n], v_d=VD[:n], a_d=AD[:n],
            tau_cmd=TC[:n], tau_applied=TA[:n],
            a_hat=None if A_hat is None else A_hat[:n], s=None if S is None else S[:n],
            parameter_names=names, a_true=a_true_value if A_hat is not None else None,
            q_meas=QM[:n], v_meas=VM[:n], x=None if X is None else X[:n], frame=frame,
            joint_names=None if joint_names is None else [str(x) for x in joint_names],
            control_rate=control_rate, plant_rate=plant_rate, extras=extras,
            metadata={
                "plant": _describe(plant), "controller": _describe(controller),
                "trajectory": _describe(trajectory), "imperfections": _describe(imp),
                "dynamics": dynamics,
            },
        )  # fmt: skip

    def diverged(error: SimulationDivergedError, n: int) -> SimulationDivergedError:
        """Attach the log of the ``n`` rows recorded before the divergence."""
        error.log = build(n) if n > 0 else None  # type: ignore[attr-defined]
        return error

    for k in range(n_rows):
        t = T[k]
        qm, vm = res.measure(q, v, rng)
        qd, vd, ad = first if k == 0 else trajectory(t)
        tau = np.asarray(controller(t, qm, vm, qd, vd, ad), dtype=np.float64)
        if tau.shape != (nv,):
            raise ShapeError(
                f"{type(controller).__name__}(...) torque", (nv,), tau.shape,
                hint="a controller returns one torque per joint",
            )  # fmt: skip
        if not np.all(np.isfinite(tau)):
            raise diverged(SimulationDivergedError(
                float(t), np.flatnonzero(~np.isfinite(tau)).tolist(),
                "the controller returned a non-finite torque",
            ), k)  # fmt: skip
        if observe is not None:
            observe(t, tau)
        if delay:
            pending.append(tau)
            tau_eff = pending.popleft() if len(pending) > delay else zero_tau
        else:
            tau_eff = tau
        tau_app = res.actuate(tau_eff)

        Q[k], V[k], QM[k], VM[k] = q, v, qm, vm
        QD[k], VD[k], AD[k] = qd, vd, ad
        TC[k], TA[k] = tau, tau_app
        if X is not None:
            X[k] = plant.frame_position(q, frame)
        if has_a_hat:
            a = np.asarray(controller.a_hat, dtype=np.float64)  # type: ignore[attr-defined]
            if A_hat is None:
                A_hat = np.empty((n_rows, a.size))
            A_hat[k] = a
        if has_s:
            if S is None:
                S = np.empty((n_rows, nv))
            S[k] = controller.s  # type: ignore[attr-defined]
        if rates is not None:
            rates[k] = rate_of(t)  # type: ignore[misc]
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

        with np.errstate(over="ignore", invalid="ignore"):  # the state is checked below
            for j in range(substeps):
                try:
                    q, v = rk4_step(f, q, v, h)
                except (ModelError, np.linalg.LinAlgError) as exc:
                    # e.g. a closed chain driven out of its range, a singular inertia
                    raise diverged(SimulationDivergedError(
                        float(t + j * h), list(range(nv)),
                        f"the plant's dynamics failed ({type(exc).__name__}: {exc})",
                    ), k + 1) from exc  # fmt: skip
                # fast test: |v_i| <= ||v|| < max_velocity, and NaN fails the comparison
                # (q's update is a combination of the velocities v_next is built from)
                if not (v @ v < vmax2 and math.isfinite(q.sum())):
                    bad = ~np.isfinite(q) | ~np.isfinite(v) | (np.abs(v) >= max_velocity)
                    if not bad.any():
                        continue  # the norm is large but every joint is within the bound
                    joints = np.flatnonzero(bad).tolist()
                    what = (
                        "non-finite state"
                        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)))
                        else f"speed above max_velocity = {max_velocity:g}"
                    )
                    raise diverged(
                        SimulationDivergedError(float(t + (j + 1) * h), joints, what), k + 1
                    )

    return build(n_rows)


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
    arr = np.asarray(a_true, dtype=np.float64).ravel()
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError("a_true must be finite")
    return arr
