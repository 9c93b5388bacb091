"""Expansion of a :class:`~regressor_ctrl.sweep.spec.SweepSpec` into runs, and one run.

:func:`scenarios` lists the scenarios (payload x trajectory x imperfections x seed),
:func:`expand` the runs (scenario x controller) as picklable :class:`RunTask` objects, and
:func:`run_task` simulates one and returns its row of the results table (a flat dict of
numbers and strings). :func:`run_task` is what every backend executes; it depends on
nothing but its task, so a run gives the same row in any process.

Seeds. ``SeedSequence(spec.seed).spawn(2)`` gives two children: the first seeds the
``numpy.random.Generator`` that draws the random payloads (in scenario order), the second
spawns one child per noise seed (``[seeds] count = n``), turned into an integer by
``generate_state(1)[0]`` and passed to ``simulate(seed=...)``. Every controller of a
scenario gets the scenario's seed: the same encoder and tachometer noise sequence (a
paired comparison), and the same payload.

Row columns (``j`` = joint number from 1; ``u`` = the joint's unit in the
:class:`~regressor_ctrl.simulation.SimulationLog`'s ``error_units``: ``deg`` for a
revolute joint, ``mm`` for a prismatic one; torques in N.m, forces in N):

- identity: ``run_id``, ``scenario_id``, ``controller``, ``controller_kind``, the
  controller's grid values ``gain.<key>``, ``payload_index``, ``payload_mass`` (kg),
  ``payload_com_x/y/z`` (m), ``payload_ixx/iyy/izz`` (kg.m^2), ``trajectory``,
  ``imperfections``, ``seed_index``, ``noise_seed``;
- outcome: ``status`` (``"ok"``, ``"diverged"``: the state blew up or left the model's
  range, ``"failed"``: the warm-start source diverged), ``diverged`` (bool),
  ``diverged_time`` (s, NaN when ok), ``message``;
- per joint: ``max_error_u_j``, ``rms_error_u_j``, ``final_error_u_j`` (e.g.
  ``max_error_deg_1``, ``max_error_mm_2``), ``peak_torque_j`` (applied),
  ``saturation_j`` (share of control steps whose command, times the actuator gain error,
  exceeds the torque limit), ``settling_time_j`` (s, first time after which the error
  stays below 1 deg, or 1 mm), and with a split time ``T`` ``max_error_motion_u_j``
  (``0 <= t <= T``) and ``max_error_after_u_j`` (``T <= t <= duration``);
- summaries, one pair per unit the robot has: ``max_error_deg`` and ``rms_error_deg``
  (worst revolute joint), ``max_error_mm`` and ``rms_error_mm`` (worst prismatic joint).
  A robot with revolute joints only has exactly the ``deg`` columns;
- estimates (adaptive): ``a_hat.<name>``, ``a_true.<name>`` per adapted parameter and
  ``estimate_error`` = ``||a_hat - a_true|| / ||a_true||`` (2-norms); NaN for the other
  controllers. For a diverged run the metric columns are NaN.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import (
    ClosureError,
    RegressorCtrlError,
    SimulationDivergedError,
    SweepSpecError,
)
from .spec import ControllerSpec, SweepSpec, _option_kwargs

__all__ = ["RunTask", "Scenario", "check_spec", "expand", "run_task", "scenarios"]


@dataclass(frozen=True)
class Scenario:
    """What the plant and the sensors see in one group of paired runs.

    Attributes
    ----------
    scenario_id : int
        Index in :func:`scenarios`.
    payload_index : int
        Index of the payload among the spec's payload points.
    mass : float
        Payload mass (kg); 0 for none.
    com : tuple of 3 floats
        Payload centre of mass in the payload link's frame (m).
    inertia : tuple of 3 floats or None
        Principal moments about the com, link axes (kg.m^2); ``None``: point mass.
    trajectory, imperfections : str
        Names of the spec's trajectory and imperfections.
    seed_index : int
        Index of the noise seed.
    noise_seed : int
        Seed given to :func:`~regressor_ctrl.simulation.simulate`.
    """

    scenario_id: int
    payload_index: int
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float] | None
    trajectory: str
    imperfections: str
    seed_index: int
    noise_seed: int


@dataclass(frozen=True)
class RunTask:
    """One run: a scenario, a controller and the spec they come from (picklable)."""

    run_id: int
    scenario: Scenario
    controller: ControllerSpec
    spec: SweepSpec


def scenarios(spec: SweepSpec) -> list[Scenario]:
    """All scenarios: payload x trajectory x imperfections x seed (seed fastest)."""
    payload_ss, _ = spec.seed_sequences()
    points = spec.payload.points(np.random.default_rng(payload_ss))
    seeds = spec.noise_seeds()
    out = []
    combos = itertools.product(
        enumerate(points), spec.trajectories, spec.imperfections, enumerate(seeds)
    )
    for sid, ((pi, (m, c, inertia)), traj, imp, (si, seed)) in enumerate(combos):
        out.append(Scenario(sid, pi, m, c, inertia, traj.name, imp.name, si, seed))
    return out


def expand(spec: SweepSpec) -> list[RunTask]:
    """All runs, ``run_id = scenario_id * n_controllers + controller index``."""
    n = len(spec.controllers)
    return [
        RunTask(sc.scenario_id * n + k, sc, ctrl, spec)
        for sc in scenarios(spec)
        for k, ctrl in enumerate(spec.controllers)
    ]


# --- models (cached per process: a worker loads the robot once) -------------------------
@functools.lru_cache(maxsize=8)
def _nominal(robot: Any) -> Any:
    from ..closed_chain import ClosedChainModel
    from ..dynamics import RobotModel
    from ..factory import load_model
    from ..models.mit_arm import MIT_ARM_URDF

    check = robot.check_physics
    if robot.is_mit_arm:
        return ClosedChainModel.from_urdf(MIT_ARM_URDF, check_physics=check)
    if robot.urdf is not None:  # a tree or, with <loop_closure>, a closed chain
        return load_model(
            robot.urdf, locked_joints=list(robot.locked_joints), check_physics=check
        )
    if robot.locked_joints:
        return RobotModel.from_example_robot_data(
            robot.name, locked_joints=list(robot.locked_joints), check_physics=check
        )
    return RobotModel.from_example_robot_data(robot.name, check_physics=check)


@functools.lru_cache(maxsize=8)
def _controller_model(robot: Any) -> Any:
    if robot.is_mit_arm:
        from ..models.mit_arm import PaperArmModel

        return PaperArmModel()
    return _nominal(robot)


@functools.lru_cache(maxsize=32)
def _parameterization(robot: Any, adapt: str, link: str | None) -> Any:
    from ..parameterization import all_parameters, base_parameters, payload_parameters

    model = _controller_model(robot)
    if adapt == "paper":
        return all_parameters(model)
    if adapt == "payload":
        return payload_parameters(model, str(link))
    return all_parameters(model) if adapt == "all" else base_parameters(model)


def _linear(robot: Any) -> np.ndarray:
    """Mask of the robot's prismatic joints, shape ``(nv,)`` (lengths in m, shown in mm)."""
    from ..simulation.units import linear_coordinates

    return linear_coordinates(_nominal(robot))


def _plant(spec: SweepSpec, sc: Scenario) -> tuple[Any, Any]:
    """``(plant, loaded)``: the simulated model and the URDF model carrying the payload."""
    nominal = _nominal(spec.robot)
    loaded = nominal
    if sc.mass > 0:
        from ..dynamics import add_payload

        inertia = None if sc.inertia is None else np.diag(sc.inertia)
        loaded = add_payload(nominal, str(spec.payload.link), sc.mass, sc.com, inertia)
    if spec.robot.is_mit_arm and spec.robot.plant == "closed_form":
        from ..models.mit_arm import PaperArmModel, paper_parameters_of

        return PaperArmModel(paper_parameters_of(loaded)), loaded
    return loaded, loaded


def _a_true(spec: SweepSpec, ctrl: ControllerSpec, loaded: Any) -> np.ndarray:
    if spec.robot.is_mit_arm:
        from ..models.mit_arm import paper_parameters_of

        return paper_parameters_of(loaded)
    param = _parameterization(spec.robot, ctrl.gains["adapt"], spec.payload.link)
    return np.asarray(param.coordinates_of(loaded.parameters), dtype=float)


def _vec(x: Any) -> Any:
    return np.asarray(x, dtype=float) if isinstance(x, tuple) else x


def _matched_gains(
    model: Any, parameters: np.ndarray, lam: Any, kd: Any, q0: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``k1 = lambda + kd / d``, ``k2 = lambda kd / d``, ``d = diag(H_hat(q0))``."""
    from ..models.mit_arm import PaperArmModel

    if isinstance(model, PaperArmModel):
        d = np.diag(PaperArmModel(parameters).mass_matrix(q0))
    else:
        # the controller's estimate, not a plant: no physical-consistency check
        estimate = model.with_parameters(parameters, check_physics=False)
        d = np.diag(estimate.mass_matrix(q0))
    lam = np.asarray(lam, dtype=float)
    kd = float(kd) if not isinstance(kd, tuple) else np.asarray(kd, dtype=float)
    return lam + kd / d, lam * kd / d


def _build_controller(
    spec: SweepSpec, ctrl: ControllerSpec, q0: np.ndarray, warm: np.ndarray | None = None
) -> Any:
    """Build the controller of ``ctrl`` (``warm``: estimates to start from / use as fixed)."""
    from ..control import (
        AdaptationOptions,
        AdaptiveController,
        ComputedTorqueController,
        PDController,
    )

    g = ctrl.gains
    model = _controller_model(spec.robot)
    if ctrl.kind == "pd":
        nv = int(model.nv)
        return PDController(Kp=_vec(g["Kp"]), Kd=_vec(g["Kd"]), nv=nv)
    if ctrl.kind == "computed_torque":
        from ..parameterization import all_parameters

        if warm is not None:
            param = _parameterization(spec.robot, _warm_adapt(spec, ctrl), spec.payload.link)
            a = np.asarray(warm, dtype=float)
        else:
            param = all_parameters(model)
            if g["parameters"] == "nominal":
                a = np.asarray(param.coordinates_of(model.parameters), dtype=float)
            else:
                a = np.asarray(g["parameters"], dtype=float)
        full = np.asarray(param.full_parameters(a), dtype=float)
        if "k1" in g:
            k1, k2 = _vec(g["k1"]), _vec(g["k2"])
        else:
            k1, k2 = _matched_gains(model, full, g["Lambda"], g["Kd"], q0)
        return ComputedTorqueController(param, k1, k2, parameters=a)
    param = _parameterization(spec.robot, g["adapt"], spec.payload.link)
    if warm is not None:
        a0 = np.asarray(warm, dtype=float)
    elif g["a_hat0"] == "zeros":
        a0 = np.zeros(int(param.n_coordinates))
    elif g["a_hat0"] == "nominal":
        a0 = np.asarray(param.coordinates_of(model.parameters), dtype=float)
    else:
        a0 = np.asarray(g["a_hat0"], dtype=float)
    gamma = g["Gamma"] if not isinstance(g["Gamma"], tuple) else np.asarray(g["Gamma"])
    return AdaptiveController(
        param if not spec.robot.is_mit_arm else model,
        Lambda=_vec(g["Lambda"]),
        Kd=_vec(g["Kd"]),
        Gamma=gamma,
        a_hat0=a0,
        options=AdaptationOptions(**_option_kwargs(ctrl.options)),
    )


def _warm_adapt(spec: SweepSpec, ctrl: ControllerSpec) -> str:
    src = next(c for c in spec.controllers if c.name == ctrl.warm_from)
    return src.gains["adapt"]


def check_spec(spec: SweepSpec) -> None:
    """Build the robot, every trajectory and controller once; bad values -> SweepSpecError.

    Raises
    ------
    SweepSpecError
        Naming the key (``robot``, ``payload.link``, ``trajectories[i]``,
        ``controllers[i]``) whose value the library rejected, with its message.
    """
    try:
        nominal = _nominal(spec.robot)
    except RegressorCtrlError as err:
        raise SweepSpecError("robot", str(err)) from None
    nv = int(nominal.nv)
    linear = _linear(spec.robot)
    if spec.payload.link is not None:
        names = getattr(nominal, "link_names", None) or getattr(nominal, "frame_names", None)
        try:
            from ..dynamics import add_payload

            add_payload(nominal, spec.payload.link, 1.0)
        except RegressorCtrlError as err:
            hint = f" (links: {list(names)[:20]})" if names else ""
            raise SweepSpecError("payload.link", f"{err}{hint}") from None
    q0 = None
    for i, traj in enumerate(spec.trajectories):
        key = f"trajectories[{i}]" if len(spec.trajectories) > 1 else "trajectory"
        try:
            built = traj.build(linear)
        except RegressorCtrlError as err:
            raise SweepSpecError(key, str(err)) from None
        q = np.asarray(built(0.0)[0])
        if q.shape != (nv,):
            raise SweepSpecError(
                key, f"has {q.size} joints; the robot {spec.robot.label} has {nv}"
            )
        q0 = q if q0 is None else q0
    assert q0 is not None  # the parser requires at least one trajectory
    for i, ctrl in enumerate(spec.controllers):
        try:
            _build_controller(spec, ctrl, q0)
        except RegressorCtrlError as err:
            raise SweepSpecError(f"controllers[{i}] ({ctrl.name})", str(err)) from None


# --- one run ----------------------------------------------------------------------------
def _window_max(t: np.ndarray, err: np.ndarray, t0: float, t1: float) -> np.ndarray:
    mask = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    return np.abs(err[mask]).max(axis=0)


def _settling(t: np.ndarray, err: np.ndarray, tol: float = 1.0) -> np.ndarray:
    out = np.zeros(err.shape[1])
    for j in range(err.shape[1]):
        above = np.flatnonzero(np.abs(err[:, j]) >= tol)
        if above.size:
            out[j] = t[min(above[-1] + 1, t.size - 1)]
    return out


def _simulate(
    spec: SweepSpec,
    sc: Scenario,
    plant: Any,
    controller: Any,
    trajectory: Any,
    imperfections: Any,
) -> Any:
    from ..simulation import simulate

    q0 = np.asarray(trajectory(0.0)[0], dtype=float)
    return simulate(
        plant,
        controller,
        trajectory,
        spec.duration,
        control_rate=spec.control_rate,
        plant_rate=spec.plant_rate,
        imperfections=imperfections,
        q0=q0,
        v0=np.zeros(q0.shape[0]),
        seed=sc.noise_seed,
        dynamics="constraint" if spec.robot.plant == "constraint" else "reduced",
        a_true=None,
        max_velocity=spec.max_velocity,
    )


def _identity(task: RunTask) -> dict[str, Any]:
    sc, ctrl = task.scenario, task.controller
    com = sc.com
    inertia = sc.inertia if sc.inertia is not None else (0.0, 0.0, 0.0)
    row: dict[str, Any] = {
        "run_id": task.run_id,
        "scenario_id": sc.scenario_id,
        "controller": ctrl.name,
        "controller_kind": ctrl.kind,
    }
    for k, v in ctrl.swept.items():
        row[f"gain.{k}"] = v if not isinstance(v, list) else str(v)
    row.update(
        {
            "payload_index": sc.payload_index,
            "payload_mass": sc.mass,
            "payload_com_x": com[0],
            "payload_com_y": com[1],
            "payload_com_z": com[2],
            "payload_ixx": inertia[0],
            "payload_iyy": inertia[1],
            "payload_izz": inertia[2],
            "trajectory": sc.trajectory,
            "imperfections": sc.imperfections,
            "seed_index": sc.seed_index,
            "noise_seed": sc.noise_seed,
        }
    )
    return row


#: Per-joint error columns, named ``{name}_{unit}_{j}`` (see the module docstring).
_ERROR_COLUMNS: tuple[str, ...] = ("max_error", "rms_error", "final_error")
_SPLIT_COLUMNS: tuple[str, ...] = ("max_error_motion", "max_error_after")


def _columns(
    spec: SweepSpec, units: list[str], values: dict[str, np.ndarray] | None
) -> dict[str, float]:
    """Flatten per-joint metrics into named columns (NaN everywhere when ``values=None``)."""
    names = [*_ERROR_COLUMNS, "peak_torque", "saturation", "settling_time"]
    if spec.effective_split_time() is not None:
        names += list(_SPLIT_COLUMNS)
    out: dict[str, float] = {}
    for name in names:
        unit = name in _ERROR_COLUMNS or name in _SPLIT_COLUMNS
        for j, u in enumerate(units):
            col = f"{name}_{u}_{j + 1}" if unit else f"{name}_{j + 1}"
            out[col] = math.nan if values is None else float(values[name][j])
    for u in dict.fromkeys(units):  # worst joint per unit, deg first for revolute robots
        idx = [j for j, uj in enumerate(units) if uj == u]
        for name in ("max_error", "rms_error"):
            out[f"{name}_{u}"] = (
                math.nan if values is None else float(np.max(values[name][idx]))
            )
    return out


def _metrics(spec: SweepSpec, log: Any, imperfections: Any) -> dict[str, float]:
    t = np.asarray(log.t)
    err = np.asarray(log.error_display())  # deg per revolute joint, mm per prismatic
    nv = err.shape[1]
    res = imperfections.resolve(nv)
    tau_cmd = np.asarray(log.tau_cmd)
    if res.torque_limit is None:
        sat = np.zeros(nv)
    else:
        gain = 1.0 if res.gain is None else res.gain
        sat = np.mean(np.abs(gain * tau_cmd) > res.torque_limit + 1e-12, axis=0)
    cols = {
        "max_error": np.abs(err).max(axis=0),
        "rms_error": np.sqrt(np.mean(err**2, axis=0)),
        "final_error": np.abs(err[-1]),
        "peak_torque": np.abs(np.asarray(log.tau_applied)).max(axis=0),
        "saturation": np.asarray(sat, dtype=float),
        "settling_time": _settling(t, err),
    }
    split = spec.effective_split_time()
    if split is not None:
        cols["max_error_motion"] = _window_max(t, err, 0.0, split)
        cols["max_error_after"] = _window_max(t, err, split, spec.duration)
    return _columns(spec, list(log.error_units), cols)


def _estimate_columns(
    names: list[str], a_hat: np.ndarray | None, a_true: np.ndarray | None
) -> dict[str, float]:
    out: dict[str, float] = {}
    for i, n in enumerate(names):
        out[f"a_hat.{n}"] = math.nan if a_hat is None else float(a_hat[i])
        out[f"a_true.{n}"] = math.nan if a_true is None else float(a_true[i])
    if a_hat is None or a_true is None:
        out["estimate_error"] = math.nan
    else:
        out["estimate_error"] = float(
            np.linalg.norm(a_hat - a_true) / max(np.linalg.norm(a_true), 1e-300)
        )
    return out


def _parameter_names(spec: SweepSpec, ctrl: ControllerSpec) -> list[str]:
    if ctrl.kind != "adaptive":
        return []
    if spec.robot.is_mit_arm:
        return ["a1", "a2", "a3", "a4"]
    param = _parameterization(spec.robot, ctrl.gains["adapt"], spec.payload.link)
    return [str(n) for n in param.names]


def run_task(task: RunTask) -> dict[str, Any]:
    """Simulate one run and return its row (see the module docstring for the columns).

    A run whose state diverges (:class:`~regressor_ctrl.exceptions.SimulationDivergedError`)
    or leaves the closed chain's range (:class:`~regressor_ctrl.exceptions.ClosureError`)
    is a row with ``status = "diverged"`` and NaN metrics; other errors propagate (they
    are bugs or a spec that :func:`check_spec` should have caught).
    """
    spec, sc, ctrl = task.spec, task.scenario, task.controller
    linear = _linear(spec.robot)
    trajectory = next(t for t in spec.trajectories if t.name == sc.trajectory).build(linear)
    imp = next(i for i in spec.imperfections if i.name == sc.imperfections).build()
    plant, loaded = _plant(spec, sc)
    q0 = np.asarray(trajectory(0.0)[0], dtype=float)
    row = _identity(task)
    names = _parameter_names(spec, ctrl)
    a_true = _a_true(spec, ctrl, loaded) if ctrl.kind == "adaptive" else None
    status, when, message = "ok", math.nan, ""
    warm = None
    if ctrl.warm_from is not None:
        src = next(c for c in spec.controllers if c.name == ctrl.warm_from)
        cold = _build_controller(spec, src, q0)
        try:
            _simulate(spec, sc, plant, cold, trajectory, imp)
            warm = np.array(cold.a_hat, dtype=float)
        except (SimulationDivergedError, ClosureError) as err:
            status, message = "failed", f"warm-start source {src.name!r} diverged: {err}"
    log = None
    controller = None
    if status == "ok":
        controller = _build_controller(spec, ctrl, q0, warm)
        try:
            log = _simulate(spec, sc, plant, controller, trajectory, imp)
        except SimulationDivergedError as err:
            status, when, message = "diverged", float(err.time), str(err)
        except ClosureError as err:
            status, message = "diverged", str(err)
    row.update(status=status, diverged=status != "ok", diverged_time=when, message=message)
    if log is None:
        from ..simulation.units import display_units

        row.update(_columns(spec, display_units(linear), None))
    else:
        row.update(_metrics(spec, log, imp))
    a_hat = None
    if log is not None and controller is not None and ctrl.kind == "adaptive":
        a_hat = np.asarray(controller.a_hat, dtype=np.float64).copy()
    row.update(_estimate_columns(names, a_hat, a_true))
    return row
