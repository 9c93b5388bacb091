"""The runs of the case study: the plants, their true parameters, the nine simulations."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..closed_chain import ClosedChainModel
from ..exceptions import InvalidInputError, ModelError, UnknownNameError
from .config import (
    _LOAD_LINK,
    _PLANTS,
    SCENARIOS,
    CaseStudyConfig,
    computed_torque_gains,
)
from .report import CaseStudyResults, RunResult

if TYPE_CHECKING:  # annotations only
    from ..protocol import DynamicsModel
    from ..simulation import SimulationLog


__all__ = [
    "admissible_states",
    "build_plant",
    "run_case_study",
    "summarize_run",
    "true_paper_parameters",
]


def summarize_run(
    scenario: str,
    controller: str,
    log: SimulationLog,
    config: CaseStudyConfig,
    a_hat_final: np.ndarray,
    a_true: np.ndarray,
) -> RunResult:
    """Compute the :class:`RunResult` metrics of a :class:`SimulationLog`."""
    imp = config.plant_imperfections
    tau_cmd = np.asarray(log.tau_cmd)
    if imp.torque_limit is None:
        saturated = np.zeros(tau_cmd.shape[1])
    else:
        gain = 1.0 + (0.0 if imp.gain_error is None else np.asarray(imp.gain_error))
        limit = np.asarray(imp.torque_limit)
        saturated = np.mean(np.abs(gain * tau_cmd) > limit + 1e-12, axis=0)
    return RunResult(
        scenario=scenario,
        controller=controller,
        max_error_deg=log.max_error_deg(0.0, config.motion_time),
        max_error_deg_after=log.max_error_deg(config.motion_time, config.duration),
        error_end_of_motion_deg=log.error_at(config.motion_time),
        final_error_deg=log.final_error_deg(),
        rms_error_deg=log.rms_error_deg(),
        peak_torque=log.peak_torque(),
        saturated_fraction=np.asarray(saturated, dtype=float),
        settling_time=log.settling_time(1.0),
        a_hat_final=np.asarray(a_hat_final, dtype=float),
        a_true=np.asarray(a_true, dtype=float),
        log=log,
    )


# --- plant -------------------------------------------------------------------------------
def admissible_states(
    n: int, seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """``n`` random states ``(q, v, vr, ar)`` of the MIT arm, each entry shape ``(2,)``.

    ``q1`` in -30..120 deg and ``q2 - q1`` in 45..130 deg (inside the linkage's 39..139
    deg with a margin), rates in -3..3 rad/s and rad/s^2; seeded.
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q1 = rng.uniform(np.deg2rad(-30.0), np.deg2rad(120.0))
        q = np.array([q1, q1 + rng.uniform(np.deg2rad(45.0), np.deg2rad(130.0))])
        v, vr, ar = (rng.uniform(-3.0, 3.0, 2) for _ in range(3))
        out.append((q, v, vr, ar))
    return out


def true_paper_parameters(
    plant: DynamicsModel, *, n_checks: int = 8, seed: int = 0, tol: float = 1e-10
) -> np.ndarray:
    """Return the paper's ``a = [a1, a2, a3, a4]`` (kg.m^2) of a 2-DoF MIT-arm model.

    Exact, with no fit: a :class:`~regressor_ctrl.models.mit_arm.PaperArmModel` gives its
    own parameters; a model built from ``mit_arm.urdf`` (the reduced closed chain,
    possibly with other inertias or a payload on ``link2``) gives
    :func:`~regressor_ctrl.models.mit_arm.paper_parameters_of` (the linear map of its
    parameter vector). The result is then checked against the plant's own dynamics:
    ``Y_paper(x) a == tau_plant(x) = H ar + C(q, v) vr + g`` at ``n_checks`` random
    admissible states ``x = (q, v, vr, ar)`` (:func:`admissible_states`), which fails
    for a model without the paper's 4-parameter structure (gravity in the plane of motion,
    joint axes not parallel, ...).

    Parameters
    ----------
    plant : DynamicsModel
        A 2-DoF model of the MIT arm (reduced closed chain, closed form, ...).
    n_checks : int
        Number of random states of the check.
    seed : int
        Seed of those states.
    tol : float
        Largest relative residual ``|Y_paper a - tau| / |tau|`` (2-norms over all the
        states) accepted. Measured on the reduced URDF model, with or without the large
        load, and on its constraint-dynamics plant: at most 4e-14.

    Returns
    -------
    numpy.ndarray
        ``a``, shape ``(4,)`` (kg.m^2).

    Raises
    ------
    ModelError
        The plant is not a 2-DoF model of the MIT arm, or its torques are not of the
        paper's form (relative residual > ``tol``).
    """
    from ..models.mit_arm import PaperArmModel, paper_parameters_of

    if getattr(plant, "nv", None) != 2:
        raise ModelError(
            f"true_paper_parameters needs a 2-DoF model of the MIT arm, got "
            f"{type(plant).__name__} with nv={getattr(plant, 'nv', None)!r}"
        )
    if isinstance(plant, PaperArmModel):
        a = np.array(plant.parameters, dtype=float)
    else:
        try:
            a = paper_parameters_of(plant)
        except UnknownNameError as err:
            raise ModelError(
                "true_paper_parameters needs a PaperArmModel or a model of "
                f"mit_arm.urdf (bodies link1, link2, crank, coupler): {err}"
            ) from err
    paper = PaperArmModel(a)
    pi = np.asarray(plant.parameters)
    gaps, taus = [], []
    for x in admissible_states(n_checks, seed):
        taus.append(plant.regressor(*x) @ pi)
        gaps.append(paper.regressor(*x) @ a - taus[-1])
    residual = float(np.linalg.norm(gaps)) / max(float(np.linalg.norm(taus)), 1e-300)
    if residual > tol:
        raise ModelError(
            f"the plant's dynamics are not of the paper's 4-parameter form (relative "
            f"residual {residual:.2e} > {tol:.0e}); is it a 2-DoF planar MIT arm?"
        )
    return a


def build_plant(
    config: CaseStudyConfig, *, load_mass: float = 0.0
) -> tuple[DynamicsModel, np.ndarray]:
    """Return ``(plant, a_true)`` for one scenario.

    Parameters
    ----------
    config : CaseStudyConfig
        ``config.plant`` selects the reduced URDF model or the closed form.
    load_mass : float
        Point mass at the tip of link 2 (kg); 0 for no load.

    Returns
    -------
    plant : DynamicsModel or MujocoPlant
        The simulated arm (with the load).
    a_true : numpy.ndarray, shape (4,)
        Its true paper parameters (:func:`true_paper_parameters`).
    """
    from ..models.mit_arm import MIT_ARM_URDF, PaperArmModel

    reduced = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    if load_mass > 0:
        from ..dynamics import add_payload

        reduced = add_payload(reduced, _LOAD_LINK, load_mass)
    a_true = true_paper_parameters(reduced)
    if config.plant == "closed_form":
        return PaperArmModel(a_true), a_true
    if config.plant == "mujoco":
        return _mujoco_plant(config, load_mass), a_true
    return reduced, a_true


def _mujoco_plant(config: CaseStudyConfig, load_mass: float) -> Any:
    """Return the MIT arm in MuJoCo: the load welded to link 2's tip, friction inside."""
    from ..dynamics import Payload
    from ..models.mit_arm import MIT_ARM_URDF
    from ..simulation import Friction, MujocoPlant, Unmodelled

    imp = config.plant_imperfections
    if config.frictionloss > 0:  # MuJoCo's dry friction in place of the smooth Coulomb
        imp = imp.replace(coulomb=None)
    payload = Payload(load_mass) if load_mass > 0 else None
    return MujocoPlant.from_model(
        ClosedChainModel.from_urdf(MIT_ARM_URDF),
        unmodelled=Unmodelled(
            frictionloss=config.frictionloss or None,
            payload_link=_LOAD_LINK if payload is not None else None,
            payload=payload,
        ),
        friction=Friction.from_imperfections(imp, 2),
    )


# --- the experiment ----------------------------------------------------------------------
def _simulate(
    plant: Any,
    controller: Any,
    trajectory: Any,
    config: CaseStudyConfig,
    q0: np.ndarray,
    callback: Callable[..., Any] | None,
) -> Any:
    from ..simulation import simulate

    imperfections = None if config.imperfections is None else config.plant_imperfections
    plant_rate: float | None = config.plant_rate
    if config.plant == "mujoco":  # the friction is the plant's, its rate MuJoCo's
        plant_rate = None
        if imperfections is not None:
            imperfections = imperfections.replace(viscous=None, coulomb=None)
    return simulate(
        plant,
        controller,
        trajectory,
        config.duration,
        control_rate=config.control_rate,
        plant_rate=plant_rate,
        imperfections=imperfections,
        q0=q0,
        v0=np.zeros(2),
        seed=config.seed,
        callback=callback,
        dynamics="constraint" if config.plant == "constraint" else "reduced",
    )


def run_case_study(
    config: CaseStudyConfig | None = None,
    *,
    callback_factory: Callable[[str, str, Any], Callable[..., Any] | None] | None = None,
    on_run: Callable[[RunResult], None] | None = None,
    scenarios: Sequence[str] | None = None,
) -> CaseStudyResults:
    """Run the nine simulations of the case study.

    Parameters
    ----------
    config : CaseStudyConfig, optional
        Settings (default: the paper's).
    scenarios : sequence of str, optional
        A subset of :data:`SCENARIOS` (default all); ``"large_load_warm"`` also runs
        ``"large_load"``, whose estimates it starts from.
    callback_factory : callable, optional
        ``callback_factory(scenario, controller, plant) -> callback or None``, passed as
        ``simulate(..., callback=...)`` (e.g. a Meshcat live view).
    on_run : callable, optional
        Called with each :class:`RunResult` as soon as it is computed (progress report).

    Returns
    -------
    CaseStudyResults
    """
    from ..adaptation_study import case_study_adaptive_controller
    from ..control import ComputedTorqueController, PDController
    from ..models.mit_arm import DRAWING_PARAMETERS, PaperArmModel
    from ..trajectories import QuinticTrajectory

    config = CaseStudyConfig() if config is None else config
    q_s, q_e = np.deg2rad(config.q_start_deg), np.deg2rad(config.q_end_deg)
    trajectory = QuinticTrajectory(q_s, q_e, config.motion_time)
    controller_model = PaperArmModel()  # the controller's model: the paper's closed form
    started = time.perf_counter()

    wanted = set(SCENARIOS if scenarios is None else scenarios)
    unknown = wanted - set(SCENARIOS)
    if unknown or not wanted:
        raise InvalidInputError(
            f"scenarios must be a non-empty subset of {list(SCENARIOS)}, got {scenarios!r}"
        )
    if "large_load_warm" in wanted:
        wanted.add("large_load")
    plants = {}
    if "no_load" in wanted:
        plants["no_load"] = build_plant(config, load_mass=0.0)
    if "large_load" in wanted:
        plants["large_load"] = plants["large_load_warm"] = build_plant(
            config, load_mass=config.load_mass
        )
    runs: dict[str, dict[str, RunResult]] = {}
    adaptive: dict[str, Any] = {}  # each scenario's adaptive controller (warm start)
    for scenario in (s for s in SCENARIOS if s in wanted):
        plant, a_true = plants[scenario]
        runs[scenario] = {}
        if scenario == "large_load_warm":
            a_warm = runs["large_load"]["adaptive"].a_hat_final
            ct_parameters, a_hat0 = a_warm, a_warm
            runs[scenario]["pd"] = replace(runs["large_load"]["pd"], scenario=scenario)
            if on_run is not None:
                on_run(runs[scenario]["pd"])
        else:
            ct_parameters, a_hat0 = np.asarray(DRAWING_PARAMETERS), np.zeros(4)
        k1, k2 = computed_torque_gains(config, ct_parameters)
        controllers: Mapping[str, tuple[Any, np.ndarray | None]] = {
            "pd": (PDController(Kp=list(config.kp), Kd=config.kd), np.zeros(0)),
            "computed_torque": (
                ComputedTorqueController(controller_model, k1, k2, parameters=ct_parameters),
                np.asarray(ct_parameters, dtype=float),
            ),
            "adaptive": (
                case_study_adaptive_controller(
                    config.law,
                    config,
                    controller_model,
                    a_hat0,
                    previous=adaptive.get("large_load") if scenario.endswith("warm") else None,
                ),
                None,
            ),
        }
        adaptive[scenario] = controllers["adaptive"][0]
        for name, (controller, fixed) in controllers.items():
            if name in runs[scenario]:
                continue
            callback = (
                None if callback_factory is None else callback_factory(scenario, name, plant)
            )
            log = _simulate(plant, controller, trajectory, config, q_s, callback)
            final = controller.a_hat if fixed is None else fixed
            run = summarize_run(scenario, name, log, config, final, a_true)
            runs[scenario][name] = run
            if on_run is not None:
                on_run(run)
    return CaseStudyResults(
        config=config,
        runs=runs,
        plant=_PLANTS[config.plant] + (", stick-slip friction" if config.stiction else ""),
        wall_time=time.perf_counter() - started,
    )
