"""Same runs, several adaptation laws: the comparison behind ``benchmarks/adaptation_laws.py``.

Two cases, each with a point-to-point and a periodic trajectory, velocity noise ``sigma``
and an optional actuator bias (the motors deliver ``(1 + bias) tau``):

``mit_arm``
    The case study's arm and its large load (0.6 kg at the tip of link 2), the paper's
    gains (``Lambda = diag(20, 15)``, ``K_D = 2``, ``Gamma = 0.2``) at 200 Hz, plant by RK4
    at 2 kHz (the closed-form model with the loaded URDF's exact parameters). The laws
    adapt the paper's ``a = [a1, a2, a3, a4]`` (kg.m^2), except ``natural``, which adapts
    all 40 inertial parameters of the URDF's reduced closed chain (``a`` is a linear map
    of them; the paper's 4 parameters are not 10-vectors, so natural adaptation is not
    defined on them). Every law starts from the no-load values (the drawing's
    ``a = [0.11, 0.0285, 0.033, 0]``, the URDF's bodies for ``natural``).
``panda``
    Franka Panda with an unknown 2 kg payload on ``panda_link7`` (centre of mass
    ``(0.02, 0, 0.12)`` m), 1 kHz control, plant by RK4 at 2 kHz, ``Lambda = 10``,
    ``K_D = 20``, ``Gamma = diag(20, 2, 2, 2, 0.2 x 6)``; the payload's 10-vector adapted
    from the same prior for every law, a 1 kg solid sphere of radius 0.3 m at the flange
    (second moments 0.018 kg.m^2, the order of the true payload's 0.03 about the flange).

Laws (:data:`LAWS`): the paper's (``tracking``), with the physical-consistency projection
(``tracking_projected``; payload only), composite with bounded-gain forgetting and each
prediction source (``composite_momentum``, ``composite_energy``, ``composite_torque``),
momentum composite fed the applied instead of the commanded torque
(``composite_momentum_applied``), momentum composite with a concurrent-learning stack of
10 recorded pairs (``composite_momentum_history``), the finite-difference-acceleration
composite law with a constant gain (``fd_composite``: what a peer library ships), natural
(``natural``) and natural with the momentum prediction (``natural_composite``). The same
``Gamma`` is the constant gain, the initial gain ``P(0)`` of BGF, and the scale of
natural's ``gamma`` (chosen so that its Euclidean gain at the prior matches ``Gamma`` on
the mass of the payload, or is at most ``Gamma`` on each of the paper's ``a`` for the MIT
arm).

Metrics (:class:`LawRun`): time after which the estimate error stays at or below 5 %
(``inf``: never), RMS of ``||s||`` over the second half, max tracking error, number of
samples with a physically inconsistent estimate, final error. The estimate error is
``||a_hat - a|| / ||a||`` on the paper's parameters for the MIT arm, and for the payload
``max(|m_hat - m| / m, ||h_hat - h|| / ||h||)`` (mass and first moment ``h = m c``, what
gravity and most of the inertia depend on; the rotational inertia about the flange is
weakly excited by any of these trajectories). Inconsistent: for the paper's ``a``, an
estimated ``H(q)`` that is not positive definite for some ``q`` (``a1 <= 0``, ``a2 <= 0``
or ``a1 a2 <= a3^2 + a4^2``); for 10-vectors, a pseudo-inertia that is not positive
definite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from .closed_chain import ClosedChainModel
from .exceptions import InvalidInputError

__all__ = [
    "CASES",
    "CASE_STUDY_LAWS",
    "LAWS",
    "SIMULATE_LAWS",
    "TRAJECTORIES",
    "LawRun",
    "PaperCoordinates",
    "StudyCase",
    "adaptive_controller_for_law",
    "build_case",
    "case_study_adaptive_controller",
    "make_controller",
    "mit_arm_natural_gamma",
    "natural_prior_and_gamma",
    "run_law",
]

CASES = ("mit_arm", "panda")
TRAJECTORIES = ("point_to_point", "periodic")
LAWS = (
    "tracking",
    "tracking_projected",
    "composite_momentum",
    "composite_energy",
    "composite_torque",
    "composite_momentum_applied",
    "composite_momentum_history",
    "fd_composite",
    "natural",
    "natural_composite",
)

PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
_PANDA_Q1 = PANDA_Q0 + np.array([0.6, 0.4, -0.5, 0.5, 0.6, -0.4, 0.8])


@dataclass
class StudyCase:
    """One robot of the study: plant, models, gains, trajectories, error coordinates."""

    name: str
    plant: Any
    param: Any  # what the Euclidean laws adapt
    a_true: np.ndarray  # true value of the error coordinates
    a_prior: np.ndarray  # initial estimate of param's coordinates
    gains: dict[str, Any]
    control_rate: float
    plant_rate: float
    duration: float
    trajectories: dict[str, Any]
    natural_param: Any = None  # what natural adapts (None: param)
    natural_prior: np.ndarray | None = None
    natural_gamma: float = 1.0
    to_error_coordinates: Any = None  # natural's a_hat -> error coordinates
    payload: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def _back_and_forth(qa, qb, move: float, hold: float, duration: float):
    from .trajectories import MultiSegment, QuinticTrajectory

    segs, durs = [], []
    t = 0.0
    a, b = np.asarray(qa, float), np.asarray(qb, float)
    while t < duration + 1e-9:
        segs += [QuinticTrajectory(a, b, move), QuinticTrajectory(b, b, hold)]
        durs += [move, hold]
        t += move + hold
        a, b = b, a
    return MultiSegment(segs, durs)


def _mit_arm_case(duration: float) -> StudyCase:
    from .case_study import LARGE_LOAD_MASS, true_paper_parameters
    from .dynamics import add_payload
    from .models.mit_arm import MIT_ARM_URDF, PaperArmModel, paper_parameter_map
    from .trajectories import SinusoidTrajectory

    reduced = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    loaded = add_payload(reduced, "end_effector", LARGE_LOAD_MASS)
    a_true = true_paper_parameters(loaded)
    a_prior = true_paper_parameters(reduced)
    A = paper_parameter_map(reduced)
    gains = {"Lambda": [20.0, 15.0], "Kd": 2.0, "Gamma": 0.2}
    pi0 = np.asarray(reduced.parameters)
    gamma = mit_arm_natural_gamma(reduced, pi0, 0.2)
    omegas = np.array([[2.1, 5.3, 1.0], [2.1, 5.3, 3.7]])
    periodic = SinusoidTrajectory(
        np.deg2rad([[30.0, 15.0, 0.0], [30.0, 15.0, 35.0]]),
        omegas / (2 * np.pi),
        offset=np.deg2rad([45.0, 134.0]),
    )
    p2p = _back_and_forth(
        np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0]), 0.5, 0.5, duration
    )
    return StudyCase(
        name="mit_arm",
        plant=PaperArmModel(a_true),
        param=PaperArmModel(),
        a_true=a_true,
        a_prior=a_prior,
        gains=gains,
        control_rate=200.0,
        plant_rate=2000.0,
        duration=duration,
        trajectories={"point_to_point": p2p, "periodic": periodic},
        natural_param=reduced,
        natural_prior=pi0.copy(),
        natural_gamma=gamma,
        to_error_coordinates=lambda a: A @ a,
    )


def mit_arm_natural_gamma(reduced: Any, prior: np.ndarray, Gamma: float) -> float:
    """Natural's ``gamma`` on the MIT arm's URDF parameters, from the paper's scalar Gamma.

    Its Euclidean gain at the prior, mapped to the paper's ``a`` (``A G A^T``, ``A`` the
    paper-parameter map), is at most ``Gamma`` on the diagonal: no coordinate of ``a``
    adapts faster than with the paper's law.
    """
    from .control.natural import euclidean_gain_at
    from .models.mit_arm import paper_parameter_map

    A = paper_parameter_map(reduced)
    G = np.zeros((prior.size, prior.size))
    for b in range(prior.size // 10):
        sl = slice(10 * b, 10 * b + 10)
        G[sl, sl] = euclidean_gain_at(prior[sl], 1.0)
    return float(Gamma) / float(np.max(np.diag(A @ G @ A.T)))


class PaperCoordinates:
    """A controller adapting the MIT-arm URDF's parameters, seen in the paper's ``a``.

    ``a_hat`` is ``A @ inner.a_hat`` (``A`` the paper-parameter map, shape (4,)), so that
    logs, tables and figures compare it with the paper's four parameters;
    :attr:`full_a_hat` is the inner estimate (all URDF parameters).
    """

    def __init__(self, inner: Any, A: np.ndarray) -> None:
        self.inner, self.A = inner, np.asarray(A)
        self.parameter_names = ["a1", "a2", "a3", "a4"]

    def reset(self) -> None:
        """Reset the inner controller."""
        self.inner.reset()

    def __call__(self, *args: Any) -> np.ndarray:
        """One step of the inner controller: torques, shape ``(nv,)`` (N.m)."""
        return self.inner(*args)

    @property
    def a_hat(self) -> np.ndarray:
        """The paper's ``a`` of the inner estimate, shape ``(4,)`` (kg.m^2)."""
        return self.A @ self.inner.a_hat

    @property
    def full_a_hat(self) -> np.ndarray:
        """The inner estimate (all URDF parameters), shape ``(p,)``."""
        return self.inner.a_hat

    @property
    def s(self) -> np.ndarray:
        """The inner controller's sliding variable, shape ``(nv,)``."""
        return self.inner.s

    def declare_imperfections(self, **imperfections: Any) -> None:
        """Forward the declared noise and torque limit (the robust rules' loop hook)."""
        self.inner.declare_imperfections(**imperfections)

    def observe_applied_torque(self, tau: np.ndarray) -> None:
        """Forward the applied torque (N.m, ``(nv,)``; the saturation rule's loop hook)."""
        self.inner.observe_applied_torque(tau)

    def __repr__(self) -> str:
        return f"PaperCoordinates({self.inner!r})"


#: Laws of the case study's adaptive controller (``CaseStudyConfig.law``, ``--law``).
CASE_STUDY_LAWS = ("tracking", "composite", "natural")


def case_study_adaptive_controller(
    law: str, config: Any, controller_model: Any, a_hat0: np.ndarray, previous: Any = None
) -> Any:
    """Build the case study's adaptive controller for ``law`` (:data:`CASE_STUDY_LAWS`).

    ``tracking``: the paper's law on ``a`` (``controller_model``, from ``a_hat0``), with
    ``config.adaptation``'s options (robust by default);
    ``composite``: momentum prediction with bounded-gain forgetting, ``P(0) = Gamma``;
    ``natural``: all 40 parameters of the URDF's reduced closed chain, from the URDF's
    (no-load) values, or from ``previous``'s final estimate (a warm start), seen through
    :class:`PaperCoordinates`. The composite and natural laws run as published
    (``AdaptationOptions.plain()``), whatever ``config.adaptation``: the case study's
    recorded runs of them; with the robust rules their final estimates are worse there
    (``docs/robust_adaptation.md``, "Composite and natural laws").
    """
    from .control import AdaptationOptions, AdaptiveController
    from .control.composite import CompositeAdaptiveController
    from .control.natural import NaturalAdaptiveController

    gains = {"Lambda": list(config.Lambda), "Kd": config.adaptive_kd}
    if law == "tracking":
        options = AdaptationOptions.named(getattr(config, "adaptation", "robust"))
        return AdaptiveController(
            controller_model, **gains, Gamma=config.Gamma, a_hat0=a_hat0, options=options
        )
    published = AdaptationOptions.plain()
    if law == "composite":
        return CompositeAdaptiveController(
            controller_model, **gains, Gamma=config.Gamma, a_hat0=a_hat0, gain="bgf",
            options=published,
        )  # fmt: skip
    if law == "natural":
        from .models.mit_arm import MIT_ARM_URDF, paper_parameter_map

        reduced = ClosedChainModel.from_urdf(MIT_ARM_URDF)
        prior = np.asarray(reduced.parameters, dtype=float)
        if isinstance(previous, PaperCoordinates):
            prior = previous.full_a_hat
        gamma = mit_arm_natural_gamma(reduced, np.asarray(reduced.parameters), config.Gamma)
        inner = NaturalAdaptiveController(
            reduced, **gains, gamma=gamma, a_hat0=prior, options=published
        )
        return PaperCoordinates(inner, paper_parameter_map(reduced))
    raise InvalidInputError(f"law must be one of {CASE_STUDY_LAWS}, got {law!r}")


#: Laws of ``regressor-ctrl simulate --law``.
SIMULATE_LAWS = ("tracking", "composite", "natural")


def natural_prior_and_gamma(param: Any, Gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Default prior and per-body ``gamma`` of natural adaptation from a Euclidean ``Gamma``.

    Prior: all parameters, the model's own (URDF) values; a payload, the 10-vector of the
    body that carries it, in the payload's frame (a guess as heavy and as spread as that
    body: consistent by construction). ``gamma_i``: natural's Euclidean gain at the prior
    equals ``Gamma`` on each body's mass, ``gamma_i = Gamma_mm / [grad^2 f(prior_i)^-1]_mm``.
    ``Gamma``: a scalar, ``(m,)`` or ``(m, m)`` for the same coordinates.
    """
    from .control.natural import euclidean_gain_at

    m = len(param.names)
    if getattr(param, "kind", "") == "payload":
        prior = np.asarray(param.coordinate_map, dtype=float) @ np.asarray(
            param.model.parameters, dtype=float
        )
    else:
        prior = np.asarray(param.model.parameters, dtype=float)[:m]
    G = np.asarray(Gamma, dtype=float)
    diag = np.full(m, float(G)) if G.ndim == 0 else (G if G.ndim == 1 else np.diag(G))
    gamma = np.array(
        [
            diag[i] / float(euclidean_gain_at(prior[i : i + 10], 1.0)[0, 0])
            for i in range(0, m, 10)
        ]
    )
    return prior, gamma


def adaptive_controller_for_law(
    law: str,
    param: Any,
    *,
    Lambda: Any,
    Kd: Any,
    Gamma: Any,
    a_hat0: Any = None,
    options: Any = None,
    prediction: str = "momentum",
) -> Any:
    """Build an adaptive controller of ``law`` (:data:`SIMULATE_LAWS`) (``simulate --law``).

    ``tracking``: :class:`~regressor_ctrl.control.AdaptiveController`;
    ``composite``: :class:`~regressor_ctrl.control.composite.CompositeAdaptiveController`
    with the ``prediction`` source and bounded-gain forgetting from ``P(0) = Gamma``;
    ``natural``: :class:`~regressor_ctrl.control.natural.NaturalAdaptiveController` on
    ``param`` (a payload, or all parameters), with :func:`natural_prior_and_gamma`.
    Each with ``options`` (default: the robust :class:`AdaptationOptions`; the composite
    and natural laws take only its dead zone and saturation rule).

    Raises
    ------
    InvalidInputError
        Unknown law, options beyond the dead zone and saturation rule with a law other
        than tracking, or natural on base parameters.
    """
    from .control import AdaptiveController
    from .control.composite import CompositeAdaptiveController
    from .control.natural import NaturalAdaptiveController

    gains = {"Lambda": Lambda, "Kd": Kd}
    if law == "tracking":
        return AdaptiveController(param, **gains, Gamma=Gamma, a_hat0=a_hat0, options=options)
    if law == "composite":
        return CompositeAdaptiveController(
            param, **gains, Gamma=Gamma, a_hat0=a_hat0, source=prediction, gain="bgf",
            options=options,
        )  # fmt: skip
    if law == "natural":
        from .control._parameters import as_parameterization
        from .control.adaptive import _inertial_blocks

        param = as_parameterization(param)
        if _inertial_blocks(param) is None:
            raise InvalidInputError(
                "natural adaptation needs 10-vector blocks (a payload, or all the "
                "parameters of the robot): not base parameters"
            )
        prior, gamma = natural_prior_and_gamma(param, Gamma)
        return NaturalAdaptiveController(
            param, **gains, gamma=gamma, a_hat0=prior, options=options
        )
    raise InvalidInputError(f"law must be one of {SIMULATE_LAWS}, got {law!r}")


def _panda_case(duration: float) -> StudyCase:
    import pinocchio as pin

    from .control.natural import euclidean_gain_at
    from .dynamics import RobotModel, add_payload
    from .parameterization import payload_parameters
    from .trajectories import SinusoidTrajectory

    panda = RobotModel.from_example_robot_data("panda")
    plant = add_payload(
        panda, "panda_link7", 2.0, com=(0.02, 0.0, 0.12), inertia=np.diag([0.01, 0.01, 0.005])
    )
    param = payload_parameters(panda, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    prior = pin.Inertia.FromSphere(1.0, 0.3).toDynamicParameters()
    Gamma = np.array([20.0, 2.0, 2.0, 2.0] + [0.2] * 6)
    gamma = Gamma[0] / float(euclidean_gain_at(prior, 1.0)[0, 0])
    rng = np.random.default_rng(0)
    omegas = np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)])
    periodic = SinusoidTrajectory(
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]),
        omegas / (2 * np.pi),
        offset=PANDA_Q0,
    )
    p2p = _back_and_forth(PANDA_Q0, _PANDA_Q1, 1.0, 0.25, duration)
    return StudyCase(
        name="panda",
        plant=plant,
        param=param,
        a_true=a_true,
        a_prior=prior,
        # K_D = 2 lambda H(q0) (the command line's default): every mode of the velocity
        # loop at lambda. A scalar K_D = 20 N.m.s/rad puts the light wrist (H_77 ~ 0.01
        # kg.m^2) at the sampled loop's limit K_D dt / H_77 ~ 2: with noise and a +2 %
        # actuator gain every law diverged there.
        gains={"Lambda": 10.0, "Kd": 2.0 * 10.0 * panda.mass_matrix(PANDA_Q0), "Gamma": Gamma},
        control_rate=1000.0,
        plant_rate=2000.0,
        duration=duration,
        trajectories={"point_to_point": p2p, "periodic": periodic},
        natural_gamma=gamma,
        payload=True,
    )


def build_case(name: str, duration: float | None = None) -> StudyCase:
    """Return the study case ``name`` (:data:`CASES`), default 6 s (MIT) / 4 s (Panda)."""
    if name == "mit_arm":
        return _mit_arm_case(6.0 if duration is None else float(duration))
    if name == "panda":
        return _panda_case(4.0 if duration is None else float(duration))
    raise InvalidInputError(f"case must be one of {CASES}, got {name!r}")


def make_controller(case: StudyCase, law: str) -> Any:
    """Build the controller of ``law`` (:data:`LAWS`) for ``case``, from its prior.

    Raises
    ------
    InvalidInputError
        Unknown law, or a law that does not apply (``tracking_projected`` on the MIT
        arm's 4 paper parameters, which are not 10-vectors).
    """
    from .control import AdaptationOptions, AdaptiveController
    from .control.composite import CompositeAdaptiveController, PredictionErrorFilter
    from .control.natural import NaturalAdaptiveController

    g = case.gains
    base = {"Lambda": g["Lambda"], "Kd": g["Kd"]}
    # the laws as published: every law without the robust default's dead zone (which
    # the study's noise would size) and saturation rule
    if law == "tracking":
        return AdaptiveController(
            case.param, **base, Gamma=g["Gamma"], a_hat0=case.a_prior,
            options=AdaptationOptions.plain(),
        )  # fmt: skip
    if law == "tracking_projected":
        if not case.payload:
            raise InvalidInputError(
                "tracking_projected needs 10-vector estimates: not on the MIT arm's 4 paper "
                "parameters"
            )
        opts = AdaptationOptions.plain(physical_consistency=True)
        return AdaptiveController(
            case.param, **base, Gamma=g["Gamma"], a_hat0=case.a_prior, options=opts
        )
    comp = {
        "composite_momentum": ("momentum", "bgf", "commanded"),
        "composite_energy": ("energy", "bgf", "commanded"),
        "composite_torque": ("torque", "bgf", "commanded"),
        "composite_momentum_applied": ("momentum", "bgf", "applied"),
        "composite_momentum_history": ("momentum", "bgf", "commanded"),
        "fd_composite": ("torque", "constant", "commanded"),
    }
    if law in comp:
        source, gain, torque = comp[law]
        return CompositeAdaptiveController(
            case.param,
            **base,
            Gamma=g["Gamma"],
            a_hat0=case.a_prior,
            source=source,
            gain=gain,
            torque=torque,
            history=10 if law.endswith("history") else 0,
            options=AdaptationOptions.plain(),
        )
    if law in ("natural", "natural_composite"):
        from .control._parameters import as_parameterization

        param = as_parameterization(case.natural_param or case.param)
        prior = case.a_prior if case.natural_prior is None else case.natural_prior
        lam = float(np.min(np.atleast_1d(g["Lambda"])))
        pred = (
            PredictionErrorFilter(param, "momentum", lam)
            if law.endswith("composite")
            else None
        )
        return NaturalAdaptiveController(
            param, **base, gamma=case.natural_gamma, a_hat0=prior, prediction=pred,
            options=AdaptationOptions.plain(),
        )  # fmt: skip
    raise InvalidInputError(f"law must be one of {LAWS}, got {law!r}")


@dataclass
class LawRun:
    """Metrics of one run (see the module docstring) and its histories."""

    case: str
    law: str
    trajectory: str
    sigma: float
    bias: float
    time_to_5pct: float
    rms_s_second_half: float
    max_error_deg: float
    n_inconsistent: int
    final_error: float
    us_per_step: float
    t: np.ndarray
    error: np.ndarray
    diverged: bool = False

    def row(self) -> dict[str, Any]:
        """Return the scalar metrics as a dict (JSON-ready)."""
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in self.__dict__.items()
            if not isinstance(v, np.ndarray)
        }


class _Timed:
    """A controller proxy that accumulates the wall time of its calls."""

    def __init__(self, ctrl: Any) -> None:
        self.ctrl = ctrl
        self.seconds = 0.0
        self.calls = 0

    def reset(self) -> None:
        self.ctrl.reset()

    def __call__(self, *args: Any) -> np.ndarray:
        import time

        t0 = time.perf_counter()
        out = self.ctrl(*args)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out

    @property
    def a_hat(self) -> np.ndarray:
        return self.ctrl.a_hat

    @property
    def s(self) -> np.ndarray:
        return self.ctrl.s


def _inconsistent(case: StudyCase, a: np.ndarray) -> bool:
    from .dynamics import is_physically_consistent

    if case.payload or (a.size % 10 == 0 and a.size != case.a_true.size):
        return any(not is_physically_consistent(a[i : i + 10]) for i in range(0, a.size, 10))
    a1, a2, a3, a4 = a
    return not (a1 > 0 and a2 > 0 and a1 * a2 > a3 * a3 + a4 * a4)


def estimate_error(case: StudyCase, a_hat: np.ndarray) -> np.ndarray:
    """Relative estimate error per sample (see the module docstring), shape ``(N,)``."""
    a_hat = np.atleast_2d(a_hat)
    if case.payload:
        a = case.a_true
        em = np.abs(a_hat[:, 0] - a[0]) / abs(a[0])
        eh = np.linalg.norm(a_hat[:, 1:4] - a[1:4], axis=1) / np.linalg.norm(a[1:4])
        return np.maximum(em, eh)
    if a_hat.shape[1] != case.a_true.size:
        a_hat = np.array([case.to_error_coordinates(x) for x in a_hat])
    return np.linalg.norm(a_hat - case.a_true, axis=1) / np.linalg.norm(case.a_true)


def time_below(t: np.ndarray, err: np.ndarray, level: float = 0.05) -> float:
    """First time after which ``err <= level`` for good (``inf`` if it ends above)."""
    above = np.flatnonzero(err > level)
    if above.size == 0:
        return float(t[0])
    if above[-1] + 1 >= err.size:
        return math.inf
    return float(t[above[-1] + 1])


def run_law(
    case: StudyCase,
    law: str,
    trajectory: str = "periodic",
    *,
    sigma: float = 0.0,
    bias: float = 0.0,
    seed: int = 0,
) -> LawRun:
    """Simulate ``law`` on ``case`` and return its metrics (see the module docstring)."""
    from .exceptions import SimulationDivergedError
    from .simulation import Imperfections, simulate

    if trajectory not in case.trajectories:
        raise InvalidInputError(
            f"trajectory must be one of {TRAJECTORIES}, got {trajectory!r}"
        )
    ctrl = make_controller(case, law)
    timed = _Timed(ctrl)
    imp = None
    if sigma or bias:
        imp = Imperfections(
            velocity_noise_std=sigma or None, gain_error=bias or None, seed=seed
        )
    cb = ctrl.simulation_callback if getattr(ctrl, "torque_source", "") == "applied" else None
    diverged = False
    try:
        log = simulate(
            case.plant, timed, case.trajectories[trajectory], case.duration,
            control_rate=case.control_rate, plant_rate=case.plant_rate,
            imperfections=imp, seed=seed, callback=cb, a_true=None,
        )  # fmt: skip
    except SimulationDivergedError as exc:
        log = exc.log  # type: ignore[attr-defined]
        diverged = True
        if log is None:
            raise
    a_hat, s_all = cast(np.ndarray, log.a_hat), cast(np.ndarray, log.s)  # adaptive runs
    err = estimate_error(case, a_hat)
    half = log.t >= 0.5 * case.duration
    s = s_all[half] if not diverged else s_all
    return LawRun(
        case=case.name,
        law=law,
        trajectory=trajectory,
        sigma=float(sigma),
        bias=float(bias),
        time_to_5pct=math.inf if diverged else time_below(log.t, err),
        rms_s_second_half=float(np.sqrt(np.mean(np.sum(s * s, axis=1)))),
        max_error_deg=float(np.rad2deg(np.abs(log.q - log.q_d).max())),
        n_inconsistent=int(sum(_inconsistent(case, a) for a in a_hat)),
        final_error=float(err[-1]),
        us_per_step=1e6 * timed.seconds / max(timed.calls, 1),
        t=log.t,
        error=err,
        diverged=diverged,
    )
