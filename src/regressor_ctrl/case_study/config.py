"""Settings of the case study: scenarios, controllers, the load, :class:`CaseStudyConfig`.

Also the computed-torque gains derived from the settings (:func:`computed_torque_gains`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import as_int, as_scalar, as_vector
from ..exceptions import InvalidInputError
from ..simulation import MIT_ARM_STATIC_FRICTION, MIT_ARM_STRIBECK_VELOCITY, Imperfections

__all__ = [
    "CONTROLLERS",
    "LARGE_LOAD_MASS",
    "SCENARIOS",
    "CaseStudyConfig",
    "computed_torque_gains",
]

#: Scenario names, in run order.
SCENARIOS: tuple[str, ...] = ("no_load", "large_load", "large_load_warm")
#: Controller names.
CONTROLLERS: tuple[str, ...] = ("pd", "computed_torque", "adaptive")

#: Mass (kg) of the large load, a point mass at the tip of link 2 (the ``end_effector``
#: frame, 0.34 m from the elbow). The paper does not give its value. 0.6 kg, as heavy as
#: link 2 itself, multiplies a2 by 3.4 (0.0285 -> 0.098 kg.m^2), a3 by 3.3 and a1 by 1.75,
#: while every controller's peak applied torque stays under the 9 N.m limit with a margin
#: (measured on the default run: PD 7.96, computed torque 5.37, adaptive 7.15 N.m on
#: joint 1; 1.0 kg drives PD and the adaptive controller into saturation on joint 1).
LARGE_LOAD_MASS: float = 0.6

#: Simulated plants and their descriptions.
_PLANTS: dict[str, str] = {
    "reduced": "reduced closed-chain model of mit_arm.urdf",
    "closed_form": "closed-form paper model with the URDF's parameters",
    "constraint": "constraint dynamics (Pinocchio) of the closed tree of mit_arm.urdf",
    "mujoco": "MuJoCo: the closed tree of mit_arm.urdf, the four-bar a connect equality",
}

_LOAD_LINK = "end_effector"


@dataclass(frozen=True)
class CaseStudyConfig:
    """Settings of the case study (defaults: the paper's values; SI, degrees where named).

    Attributes
    ----------
    q_start_deg, q_end_deg : tuple of float
        Start and end of the quintic (deg).
    motion_time : float
        Duration of the quintic (s); regulation follows until ``duration``.
    duration : float
        Length of each run (s).
    control_rate : float
        Controller rate (Hz).
    plant_rate : float or None
        Integration rate of the plant (Hz), a multiple of ``control_rate``; ``None``
        (default): the simulator's accuracy rule
        (:func:`regressor_ctrl.simulation.plant.default_plant_rate`), which picks 1 kHz
        here (5 RK4 steps per 200 Hz period; 1.9e-9 rad from a converged run).
    kp, kd : PD gains (N.m/rad, N.m.s/rad).
    Lambda, adaptive_kd, Gamma : adaptive gains: ``Lambda`` per joint (1/s), ``K_D``
        (N.m.s/rad), the scalar adaptation gain ``Gamma`` (``Gamma I``).
    load_mass : float
        Large-load mass (kg), at the tip of link 2.
    imperfections : Imperfections or None
        Plant and sensor imperfections; default the MIT-arm preset
        (:meth:`Imperfections.mit_arm`); ``None`` is a perfect plant, as in
        :func:`regressor_ctrl.simulation.simulate`.
    plant : {"reduced", "closed_form", "constraint", "mujoco"}
        ``"reduced"``: the URDF's closed chain reduced to ``(q1, q2)``; ``"closed_form"``:
        the paper's model with the reduced model's true parameters (faster);
        ``"constraint"``: the URDF's closed tree integrated with Pinocchio's
        ``constraintDynamics`` (an independent dynamics path); ``"mujoco"``: MuJoCo
        (:class:`~regressor_ctrl.simulation.MujocoPlant`) compiling the URDF, the
        four-bar a soft equality, RK4 at 10 kHz (``plant_rate`` is then not used), the
        load a welded MuJoCo body, the imperfections' friction applied by MuJoCo.
    frictionloss : float
        MuJoCo's dry friction per joint (N.m, ``>= 0``; ``plant="mujoco"`` only), which
        has a static (sticking) regime; when positive it replaces the imperfections'
        smooth Coulomb term. Default 0.
    stiction : bool
        Stick-slip friction on the built-in plants (not ``"mujoco"``: use
        ``frictionloss`` there): the imperfections get the MIT-arm preset's break-away
        torque :data:`~regressor_ctrl.simulation.MIT_ARM_STATIC_FRICTION` (0.075 N.m,
        1.5 times the Coulomb level) and Stribeck velocity
        :data:`~regressor_ctrl.simulation.MIT_ARM_STRIBECK_VELOCITY` (0.01 rad/s), as
        ``Imperfections.mit_arm(stiction=True)``; the joints then stick at rest
        (``docs/stiction.md``). Default ``False`` (the smooth friction of the paper's
        findings table).
    seed : int
        Seed of the sensor noise.
    law : {"tracking", "composite", "natural"}
        Adaptation law of the adaptive controller (see
        :func:`regressor_ctrl.adaptation_study.case_study_adaptive_controller`): the
        paper's (default), composite with bounded-gain forgetting, or natural on the
        URDF's 40 parameters (estimates reported as the paper's ``a``).
    adaptation : {"robust", "plain"}
        The tracking law's options (:meth:`regressor_ctrl.control.AdaptationOptions.named`):
        ``"robust"`` (default: dead zone sized from the imperfections' noise, no update on
        clipped joints) or ``"plain"``, the paper's eq. (7) as printed. The composite and
        natural laws run as published in the case study and ignore it
        (:func:`regressor_ctrl.adaptation_study.case_study_adaptive_controller`).
    """

    q_start_deg: tuple[float, float] = (20.0, 100.0)
    q_end_deg: tuple[float, float] = (70.0, 160.0)
    motion_time: float = 0.5
    duration: float = 1.0
    control_rate: float = 200.0
    plant_rate: float | None = None
    kp: tuple[float, float] = (40.0, 30.0)
    kd: float = 2.0
    Lambda: tuple[float, float] = (20.0, 15.0)
    adaptive_kd: float = 2.0
    Gamma: float = 0.2
    load_mass: float = LARGE_LOAD_MASS
    imperfections: Imperfections | None = field(default_factory=Imperfections.mit_arm)
    plant: str = "reduced"
    seed: int = 0
    frictionloss: float = 0.0
    law: str = "tracking"
    stiction: bool = False
    adaptation: str = "robust"

    def __post_init__(self) -> None:
        from ..adaptation_study import CASE_STUDY_LAWS
        from ..models.mit_arm import ELBOW_RANGE_DEG, SHOULDER_RANGE_DEG

        if self.plant not in _PLANTS:
            raise InvalidInputError(
                f"plant must be one of {sorted(_PLANTS)}, got {self.plant!r}"
            )
        if self.law not in CASE_STUDY_LAWS:
            raise InvalidInputError(f"law must be one of {CASE_STUDY_LAWS}, got {self.law!r}")
        from ..control.adaptation import ADAPTATIONS

        if self.adaptation not in ADAPTATIONS:
            raise InvalidInputError(
                f"adaptation must be one of {ADAPTATIONS}, got {self.adaptation!r}"
            )
        scalars = ("motion_time", "duration", "control_rate", "plant_rate", "Gamma", "kd")
        for name in (*scalars, "adaptive_kd"):
            if name == "plant_rate" and self.plant_rate is None:
                continue  # the simulator's accuracy rule
            as_scalar(name, getattr(self, name), positive=True)
        as_scalar("load_mass", self.load_mass, non_negative=True)
        if self.duration < self.motion_time:
            raise InvalidInputError(
                f"duration ({self.duration} s) must be at least motion_time "
                f"({self.motion_time} s)"
            )
        for name in ("kp", "Lambda"):
            as_vector(name, getattr(self, name), 2, positive=True)  # one per joint
        for name in ("q_start_deg", "q_end_deg"):
            q1, q2 = as_vector(name, getattr(self, name), 2)
            (lo1, hi1), (lo, hi) = SHOULDER_RANGE_DEG, ELBOW_RANGE_DEG
            if not lo1 <= q1 <= hi1:
                raise InvalidInputError(
                    f"{name} = {tuple(getattr(self, name))}: the shoulder angle q1 = {q1:g} "
                    f"deg is outside its range {lo1:g}..{hi1:g} deg"
                )
            if not lo <= q2 - q1 <= hi:
                raise InvalidInputError(
                    f"{name} = {tuple(getattr(self, name))}: the elbow angle q2 - q1 = "
                    f"{q2 - q1:g} deg is outside the linkage's range {lo:g}..{hi:g} deg "
                    "(q2 is the ABSOLUTE angle of link 2)"
                )
        as_scalar("frictionloss", self.frictionloss, non_negative=True)
        if self.frictionloss > 0 and self.plant != "mujoco":
            raise InvalidInputError(
                f"frictionloss ({self.frictionloss:g} N.m) is MuJoCo's dry friction: it needs "
                f"plant='mujoco', got plant={self.plant!r}"
            )
        if not isinstance(self.stiction, (bool, np.bool_)):
            raise InvalidInputError(f"stiction must be True or False, got {self.stiction!r}")
        if self.stiction:
            if self.plant == "mujoco":
                raise InvalidInputError(
                    "stiction is the built-in plant's stick-slip friction; MuJoCo has its "
                    "own dry friction: use frictionloss (e.g. 0.05 N.m) with plant='mujoco', "
                    "or another plant with stiction"
                )
            if self.imperfections is None:
                raise InvalidInputError(
                    "stiction adds a break-away torque to the imperfections' friction, and "
                    "imperfections=None (ideal) has none: give imperfections (e.g. "
                    "Imperfections.mit_arm()) or leave stiction=False"
                )
            if self.imperfections.static_friction is not None:
                raise InvalidInputError(
                    "stiction=True sets the preset's static friction, and the imperfections "
                    f"already have static_friction={self.imperfections.static_friction!r}: "
                    "give one or the other"
                )
        as_int("seed", self.seed)

    @property
    def plant_imperfections(self) -> Imperfections:
        """The imperfections simulated (``Imperfections.ideal()`` for ``None``).

        With ``stiction``, the given imperfections plus the stick-slip preset.
        """
        if self.imperfections is None:
            return Imperfections.ideal()
        if self.stiction:
            return self.imperfections.replace(
                static_friction=MIT_ARM_STATIC_FRICTION,
                stribeck_velocity=MIT_ARM_STRIBECK_VELOCITY,
            )
        return self.imperfections


def computed_torque_gains(
    config: CaseStudyConfig, a_hat: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(k1, k2)`` matching the adaptive loop's poles (see the module docstring).

    ``k1_i = Lambda_i + K_D / a_hat_i``, ``k2_i = Lambda_i K_D / a_hat_i`` (i = 1, 2), with
    ``a_hat_1, a_hat_2`` the diagonal of ``H_hat``: the error dynamics
    ``e_ddot + k1 e_dot + k2 e = 0`` have poles ``-Lambda_i`` and ``-K_D / a_hat_i``.

    Parameters
    ----------
    config : CaseStudyConfig
        Supplies ``Lambda`` (shape ``(2,)``, 1/s) and ``adaptive_kd`` (``K_D``,
        N.m.s/rad).
    a_hat : array_like, shape (4,) (or at least (2,))
        The paper's parameters ``[a1, a2, a3, a4]`` (kg.m^2); only ``a1, a2`` are used.

    Returns
    -------
    k1 : numpy.ndarray, shape (2,)
        Velocity gains (1/s).
    k2 : numpy.ndarray, shape (2,)
        Position gains (1/s^2).

    Raises
    ------
    InvalidInputError
        If ``a1 <= 0`` or ``a2 <= 0``.
    """
    lam = np.asarray(config.Lambda, dtype=float)
    diag = np.asarray(a_hat, dtype=float)[:2]
    if np.any(diag <= 0):
        raise InvalidInputError(f"computed torque needs a1, a2 > 0, got {diag.tolist()}")
    kd = float(config.adaptive_kd)
    return lam + kd / diag, lam * kd / diag
