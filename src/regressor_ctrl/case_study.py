"""The paper's experiment (Slotine & Li 1988, section 4) in simulation on the MIT arm.

Three controllers track the same 1 s run on a simulated MIT arm with the real arm's
imperfections (:meth:`regressor_ctrl.simulation.Imperfections.mit_arm`: 9 N.m saturation,
0.045 deg encoders, tachometer noise, viscous and Coulomb friction, 5 % actuator gain
errors; 200 Hz control; all seeded):

- **PD** ``tau = -K_D e_dot - K_P e`` with ``K_D = 2.0`` N.m.s/rad, ``K_P = [40, 30]``
  N.m/rad (paper, section 4.1);
- **computed torque** ``tau = H_hat (a_d - k1 e_dot - k2 e) + C_hat v`` with the paper's
  drawing parameters ``a = [0.11, 0.0285, 0.033, 0]`` kg.m^2 (section 4.2). The paper does
  not print ``k1, k2``; they are chosen so that, with exact parameters, the computed-torque
  error dynamics ``e_ddot + k1 e_dot + k2 e = 0`` have the same poles as the adaptive loop
  with exact estimates (``e`` decays at ``Lambda_i``, ``s`` at ``K_D / H_ii``):
  ``k1_i = Lambda_i + K_D / a_i``, ``k2_i = Lambda_i K_D / a_i`` with ``a_i`` the drawing
  ``a1``, ``a2`` -> ``k1 = [38.2, 85.2]`` 1/s, ``k2 = [363.6, 1052.6]`` 1/s^2.
  (The PD gains are the adaptive controller's feedback ``K_D s = K_D e_dot + K_D Lambda e``:
  ``K_P = K_D Lambda = [40, 30]``, so the three loops have matched bandwidths.)
- **Slotine-Li adaptive** (eqs. (6)-(8)) on the closed-form 4-parameter model,
  ``Lambda = diag(20, 15)``, ``K_D = 2.0``, ``Gamma = 0.2 I``, ``a_hat(0) = 0``.

Scenarios: ``no_load``; ``large_load`` (a point mass :data:`LARGE_LOAD_MASS` kg at the tip
of link 2, the ``end_effector`` frame 0.34 m from the elbow, chosen as the largest round
mass as heavy as link 2, keeping every controller's peak torque under the 9 N.m limit, see
:data:`LARGE_LOAD_MASS`); ``large_load_warm`` (the adaptive controller starts from the
estimates at the end of the ``large_load`` run, and the computed-torque controller uses
those estimates as its fixed parameters, the paper's conclusion that adaptation is a way
of obtaining parameters for fixed-parameter controllers; PD has no parameters, its entry
is the ``large_load`` run).

The run: a quintic from ``q_s = [20, 100]`` deg to ``q_e = [70, 160]`` deg in 0.5 s, then
0.5 s of regulation at ``q_e``. (The paper prints ``q_e = [70, 100]`` deg, which would put
the relative angle ``q2 - q1`` at 30 deg, outside the linkage's 39..139 deg range; see
``REFERENCE.md``. The chosen end point keeps ``q2 - q1`` at 80..90 deg and moves both
joints, so all four parameters are excited.)

The plant is the reduced closed-chain model of ``urdf/mit_arm.urdf`` (the four-bar closed
by constraint reduction); its true ``a`` (the values the adaptive estimates should reach)
is the exact linear map of the plant's parameters, checked against the plant's own
dynamics, by :func:`true_paper_parameters`.

Usage::

    results = run_case_study()
    print(results.table())
    results.save("results")          # results.json + figures
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import InvalidInputError, ModelError, UnknownNameError
from .simulation import Imperfections

__all__ = [
    "CONTROLLERS",
    "LARGE_LOAD_MASS",
    "SCENARIOS",
    "CaseStudyConfig",
    "CaseStudyResults",
    "RunResult",
    "admissible_states",
    "build_plant",
    "computed_torque_gains",
    "run_case_study",
    "true_paper_parameters",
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
    "reduced": "reduced closed-chain model of urdf/mit_arm.urdf",
    "closed_form": "closed-form paper model with the URDF's parameters",
    "constraint": "constraint dynamics (Pinocchio) of the closed tree of urdf/mit_arm.urdf",
}

_LOAD_LINK = "end_effector"


def _number(name: str, value: Any) -> float:
    """``float(value)``, finite, or an InvalidInputError naming ``name``."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(out):
        raise InvalidInputError(f"{name} must be a finite number, got {value!r}")
    return out


def _joint_pair(name: str, value: Any) -> np.ndarray:
    """Two finite numbers (one per joint), shape ``(2,)``, or an InvalidInputError."""
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        out = np.empty(0)
    if out.shape != (2,) or not np.all(np.isfinite(out)):
        raise InvalidInputError(
            f"{name} must be two finite numbers (joint 1, joint 2), got {value!r}"
        )
    return out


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
    plant_rate : float
        Integration rate of the plant (Hz), a multiple of ``control_rate``.
    kp, kd : PD gains (N.m/rad, N.m.s/rad).
    Lambda, adaptive_kd, Gamma : adaptive gains: ``Lambda`` per joint (1/s), ``K_D``
        (N.m.s/rad), the scalar adaptation gain ``Gamma`` (``Gamma I``).
    load_mass : float
        Large-load mass (kg), at the tip of link 2.
    imperfections : Imperfections or None
        Plant and sensor imperfections; default the MIT-arm preset
        (:meth:`Imperfections.mit_arm`); ``None`` is a perfect plant, as in
        :func:`regressor_ctrl.simulation.simulate`.
    plant : {"reduced", "closed_form", "constraint"}
        ``"reduced"``: the URDF's closed chain reduced to ``(q1, q2)``; ``"closed_form"``:
        the paper's model with the reduced model's true parameters (faster);
        ``"constraint"``: the URDF's closed tree integrated with Pinocchio's
        ``constraintDynamics`` (an independent dynamics path).
    seed : int
        Seed of the sensor noise.
    """

    q_start_deg: tuple[float, float] = (20.0, 100.0)
    q_end_deg: tuple[float, float] = (70.0, 160.0)
    motion_time: float = 0.5
    duration: float = 1.0
    control_rate: float = 200.0
    plant_rate: float = 2000.0
    kp: tuple[float, float] = (40.0, 30.0)
    kd: float = 2.0
    Lambda: tuple[float, float] = (20.0, 15.0)
    adaptive_kd: float = 2.0
    Gamma: float = 0.2
    load_mass: float = LARGE_LOAD_MASS
    imperfections: Imperfections | None = field(default_factory=Imperfections.mit_arm)
    plant: str = "reduced"
    seed: int = 0

    def __post_init__(self) -> None:
        from .models.mit_arm import ELBOW_RANGE_DEG, SHOULDER_RANGE_DEG

        if self.plant not in _PLANTS:
            raise InvalidInputError(
                f"plant must be one of {sorted(_PLANTS)}, got {self.plant!r}"
            )
        scalars = ("motion_time", "duration", "control_rate", "plant_rate", "Gamma", "kd")
        for name in (*scalars, "adaptive_kd"):
            value = _number(name, getattr(self, name))
            if not value > 0:
                raise InvalidInputError(f"{name} must be a positive number, got {value!r}")
        if not _number("load_mass", self.load_mass) >= 0:
            raise InvalidInputError(f"load_mass must be >= 0 kg, got {self.load_mass!r}")
        if self.duration < self.motion_time:
            raise InvalidInputError(
                f"duration ({self.duration} s) must be at least motion_time "
                f"({self.motion_time} s)"
            )
        for name in ("kp", "Lambda"):
            if not np.all(_joint_pair(name, getattr(self, name)) > 0):
                raise InvalidInputError(
                    f"{name} must be positive (one value per joint), got "
                    f"{getattr(self, name)!r}"
                )
        for name in ("q_start_deg", "q_end_deg"):
            q1, q2 = _joint_pair(name, getattr(self, name))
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
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise InvalidInputError(f"seed must be a non-negative integer, got {self.seed!r}")

    @property
    def plant_imperfections(self) -> Imperfections:
        """The imperfections simulated (``Imperfections.ideal()`` for ``None``)."""
        return Imperfections.ideal() if self.imperfections is None else self.imperfections


@dataclass(frozen=True)
class RunResult:
    """One run (scenario x controller), with the errors that the paper compares.

    Attributes
    ----------
    scenario, controller : str
        Names from :data:`SCENARIOS` and :data:`CONTROLLERS`.
    max_error_deg : numpy.ndarray, shape (2,)
        ``max |q - q_d|`` per joint over ``[0, motion_time]`` (deg).
    max_error_deg_after : numpy.ndarray, shape (2,)
        ``max |q - q_d|`` over ``[motion_time, duration]`` (deg), the regulation phase.
    error_end_of_motion_deg : numpy.ndarray, shape (2,)
        ``|q - q_d|`` at ``t = motion_time`` (deg).
    final_error_deg : numpy.ndarray, shape (2,)
        ``|q - q_d|`` at the end of the run (deg).
    rms_error_deg : numpy.ndarray, shape (2,)
        RMS error over the whole run (deg).
    peak_torque : numpy.ndarray, shape (2,)
        ``max |tau_applied|`` (N.m).
    saturated_fraction : numpy.ndarray, shape (2,)
        Fraction of control steps where the command exceeded the torque limit.
    settling_time : numpy.ndarray, shape (2,)
        First time (s) after which ``|q - q_d|`` stays below 1 deg until the end (0 if it
        never exceeds 1 deg; the run's duration if it is above 1 deg at the end).
    a_hat_final : numpy.ndarray, shape (4,) or (0,)
        Final estimate (adaptive), fixed parameters (computed torque), empty (PD).
    a_true : numpy.ndarray, shape (4,)
        The plant's true ``a`` (kg.m^2).
    log : SimulationLog
        The whole run.
    """

    scenario: str
    controller: str
    max_error_deg: np.ndarray
    max_error_deg_after: np.ndarray
    error_end_of_motion_deg: np.ndarray
    final_error_deg: np.ndarray
    rms_error_deg: np.ndarray
    peak_torque: np.ndarray
    saturated_fraction: np.ndarray
    settling_time: np.ndarray
    a_hat_final: np.ndarray
    a_true: np.ndarray
    log: Any = field(repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (lists of floats; the keys of issue 5 plus a few more)."""
        return {
            "max_error_deg": self.max_error_deg.tolist(),
            "max_error_deg_after_0.5s": self.max_error_deg_after.tolist(),
            "final_error_deg": self.final_error_deg.tolist(),
            "a_hat_final": self.a_hat_final.tolist(),
            "a_true": self.a_true.tolist(),
            "error_end_of_motion_deg": self.error_end_of_motion_deg.tolist(),
            "rms_error_deg": self.rms_error_deg.tolist(),
            "peak_torque_Nm": self.peak_torque.tolist(),
            "saturated_fraction": self.saturated_fraction.tolist(),
            "settling_time_1deg_s": self.settling_time.tolist(),
        }


def settling_time(t: np.ndarray, err_deg: np.ndarray, tol_deg: float = 1.0) -> np.ndarray:
    """Per joint, the first sample time after which ``|err| < tol_deg`` until the end (s).

    ``t`` has shape (N,), ``err_deg`` (N, n). 0 if the error is always below the tolerance,
    ``t[-1]`` if it is above it at the last sample.
    """
    out = np.zeros(err_deg.shape[1])
    for j in range(err_deg.shape[1]):
        above = np.flatnonzero(np.abs(err_deg[:, j]) >= tol_deg)
        if above.size:
            out[j] = t[min(above[-1] + 1, t.size - 1)]
    return out


def _window_max(t: np.ndarray, err: np.ndarray, t0: float, t1: float) -> np.ndarray:
    mask = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    return np.abs(err[mask]).max(axis=0)


def summarize_run(
    scenario: str,
    controller: str,
    log: Any,
    config: CaseStudyConfig,
    a_hat_final: np.ndarray,
    a_true: np.ndarray,
) -> RunResult:
    """Compute the :class:`RunResult` metrics of a :class:`SimulationLog`."""
    t = np.asarray(log.t)
    err = np.rad2deg(np.asarray(log.q) - np.asarray(log.q_d))
    i_end = int(np.argmin(np.abs(t - config.motion_time)))
    limit = config.plant_imperfections.torque_limit
    tau_cmd = np.asarray(log.tau_cmd)
    if limit is None:
        saturated = np.zeros(err.shape[1])
    else:
        gain = config.plant_imperfections.gain_error
        gain = 1.0 + (0.0 if gain is None else np.asarray(gain))
        saturated = np.mean(np.abs(gain * tau_cmd) > np.asarray(limit) + 1e-12, axis=0)
    return RunResult(
        scenario=scenario,
        controller=controller,
        max_error_deg=_window_max(t, err, 0.0, config.motion_time),
        max_error_deg_after=_window_max(t, err, config.motion_time, config.duration),
        error_end_of_motion_deg=np.abs(err[i_end]),
        final_error_deg=np.abs(err[-1]),
        rms_error_deg=np.sqrt(np.mean(err**2, axis=0)),
        peak_torque=np.abs(np.asarray(log.tau_applied)).max(axis=0),
        saturated_fraction=np.asarray(saturated, dtype=float),
        settling_time=settling_time(t, err),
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
    plant: Any, *, n_checks: int = 8, seed: int = 0, tol: float = 1e-10
) -> np.ndarray:
    """Return the paper's ``a = [a1, a2, a3, a4]`` (kg.m^2) of a 2-DoF MIT-arm model.

    Exact, with no fit: a :class:`~regressor_ctrl.models.mit_arm.PaperArmModel` gives its
    own parameters; a model built from ``urdf/mit_arm.urdf`` (the reduced closed chain,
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
    from .models.mit_arm import PaperArmModel, paper_parameters_of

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
                f"urdf/mit_arm.urdf (bodies link1, link2, crank, coupler): {err}"
            ) from err
    paper = PaperArmModel(a)
    pi = np.asarray(plant.parameters)
    gaps, taus = [], []
    for x in admissible_states(n_checks, seed):
        taus.append(plant.regressor(*x) @ pi)
        gaps.append(paper.regressor(*x) @ a - taus[-1])
    residual = float(np.linalg.norm(gaps) / max(np.linalg.norm(taus), 1e-300))
    if residual > tol:
        raise ModelError(
            f"the plant's dynamics are not of the paper's 4-parameter form (relative "
            f"residual {residual:.2e} > {tol:.0e}); is it a 2-DoF planar MIT arm?"
        )
    return a


def build_plant(config: CaseStudyConfig, *, load_mass: float = 0.0) -> tuple[Any, np.ndarray]:
    """Return ``(plant, a_true)`` for one scenario.

    Parameters
    ----------
    config : CaseStudyConfig
        ``config.plant`` selects the reduced URDF model or the closed form.
    load_mass : float
        Point mass at the tip of link 2 (kg); 0 for no load.

    Returns
    -------
    plant : DynamicsModel
        The simulated arm (with the load).
    a_true : numpy.ndarray, shape (4,)
        Its true paper parameters (:func:`true_paper_parameters`).
    """
    from .dynamics import RobotModel
    from .models.mit_arm import MIT_ARM_URDF, PaperArmModel

    reduced = RobotModel.from_urdf(MIT_ARM_URDF)
    if load_mass > 0:
        from .dynamics import add_payload

        reduced = add_payload(reduced, _LOAD_LINK, load_mass)
    a_true = true_paper_parameters(reduced)
    if config.plant == "closed_form":
        return PaperArmModel(a_true), a_true
    return reduced, a_true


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


# --- results -----------------------------------------------------------------------------
@dataclass
class CaseStudyResults:
    """All runs of the case study, with the table, the JSON and the figures.

    Attributes
    ----------
    config : CaseStudyConfig
        The settings used.
    runs : dict[str, dict[str, RunResult]]
        ``runs[scenario][controller]``.
    plant : str
        Description of the simulated plant.
    wall_time : float
        Seconds taken by the simulations.
    """

    config: CaseStudyConfig
    runs: dict[str, dict[str, RunResult]]
    plant: str
    wall_time: float = 0.0

    def __getitem__(self, key: str) -> dict[str, RunResult]:
        return self.runs[key]

    # --- the paper's findings ---------------------------------------------------------
    def findings(self) -> dict[str, bool]:
        """Evaluate the paper's qualitative findings (section 4) on these numbers.

        - ``adaptive_beats_pd_no_load``: with no load, the adaptive errors at the end of
          the motion (``t = motion_time``) are smaller than PD's on both joints;
        - ``pd_does_not_settle_large_load``: with the large load, PD's errors have not
          settled when the motion ends: its maximum error over the regulation phase
          exceeds 1 deg and 10 times the adaptive one on both joints, and on its worst
          joint it needs more than 0.2 s of regulation to get within 1 deg for good;
        - ``computed_torque_degrades_most_on_joint_2``: the load increases the computed
          torque's maximum error on both joints, most on joint 2;
        - ``adaptive_best_large_load``: with the large load, adaptive has the smallest
          maximum error (over the whole run) of the three on both joints;
        - ``warm_adaptive_within_1deg``: warm-started, the adaptive errors stay within
          1 deg on both joints over the whole run.

        Findings whose scenarios were not run are left out.
        """
        r = self.runs
        out: dict[str, bool] = {}

        def whole(run: RunResult) -> np.ndarray:
            return np.maximum(run.max_error_deg, run.max_error_deg_after)

        if "no_load" in r:
            nl = r["no_load"]
            out["adaptive_beats_pd_no_load"] = bool(
                np.all(
                    nl["adaptive"].error_end_of_motion_deg < nl["pd"].error_end_of_motion_deg
                )
            )
        if "large_load" in r:
            ll = r["large_load"]
            out["pd_does_not_settle_large_load"] = bool(
                np.all(ll["pd"].max_error_deg_after > 1.0)
                and np.all(
                    ll["pd"].max_error_deg_after > 10 * ll["adaptive"].max_error_deg_after
                )
                and ll["pd"].settling_time.max() > self.config.motion_time + 0.2
            )
        if "no_load" in r and "large_load" in r:
            ct_increase = (
                r["large_load"]["computed_torque"].max_error_deg
                - r["no_load"]["computed_torque"].max_error_deg
            )
            out["computed_torque_degrades_most_on_joint_2"] = bool(
                np.all(ct_increase > 0) and ct_increase[1] > ct_increase[0]
            )
        if "large_load" in r:
            ll = r["large_load"]
            out["adaptive_best_large_load"] = bool(
                np.all(whole(ll["adaptive"]) < whole(ll["pd"]))
                and np.all(whole(ll["adaptive"]) < whole(ll["computed_torque"]))
            )
        if "large_load_warm" in r:
            out["warm_adaptive_within_1deg"] = bool(
                np.all(whole(r["large_load_warm"]["adaptive"]) < 1.0)
            )
        return out

    # --- output -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Return the ``results.json`` content (shape of issue 5, plus config and findings)."""
        from .models.mit_arm import DRAWING_PARAMETERS

        c = self.config
        k1, k2 = computed_torque_gains(c, DRAWING_PARAMETERS)
        return {
            "scenarios": {
                s: {k: run.to_dict() for k, run in runs.items()}
                for s, runs in self.runs.items()
            },
            "paper_findings": self.findings(),
            "plant": self.plant,
            "load": {"mass_kg": c.load_mass, "link": _LOAD_LINK, "com_m": [0.0, 0.0, 0.0]},
            "config": {
                "q_start_deg": list(c.q_start_deg),
                "q_end_deg": list(c.q_end_deg),
                "motion_time_s": c.motion_time,
                "duration_s": c.duration,
                "control_rate_hz": c.control_rate,
                "plant_rate_hz": c.plant_rate,
                "pd": {"kp": list(c.kp), "kd": c.kd},
                "computed_torque": {
                    "parameters": DRAWING_PARAMETERS.tolist(),
                    "k1": k1.tolist(),
                    "k2": k2.tolist(),
                },
                "adaptive": {"lambda": list(c.Lambda), "kd": c.adaptive_kd, "gamma": c.Gamma},
                "imperfections": _imperfections_dict(c.plant_imperfections),
                "seed": c.seed,
            },
            "parameter_names": ["a1", "a2", "a3", "a4"],
            "units": {"errors": "deg", "torques": "N.m", "parameters": "kg.m^2"},
            "wall_time_s": self.wall_time,
        }

    def save_json(self, path: str | os.PathLike) -> Path:
        """Write :meth:`to_dict` as JSON to ``path``; return the path."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        return path

    def save_figures(self, folder: str | os.PathLike) -> list[Path]:
        """Write the figures (errors, estimates, torques per scenario) as PNG files."""
        from .plotting import plot_parameter_estimates, plot_torques, plot_tracking_errors

        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        labels = {"pd": "PD", "computed_torque": "computed torque", "adaptive": "adaptive"}
        marks = [self.config.motion_time]
        limit = self.config.plant_imperfections.torque_limit
        paths: list[Path] = []
        for scenario, runs in self.runs.items():
            logs = {labels[k]: run.log for k, run in runs.items()}
            title = scenario.replace("_", " ")
            p = folder / f"tracking_errors_{scenario}.png"
            plot_tracking_errors(logs, p, title=f"tracking errors, {title}", mark_times=marks)
            paths.append(p)
            p = folder / f"torques_{scenario}.png"
            plot_torques(
                logs, p, torque_limit=limit, title=f"torques, {title}", mark_times=marks
            )
            paths.append(p)
            adaptive = runs["adaptive"]
            p = folder / f"parameter_estimates_{scenario}.png"
            plot_parameter_estimates(
                adaptive.log,
                p,
                a_true=adaptive.a_true,
                parameter_names=["a1", "a2", "a3", "a4"],
                title=f"adaptive estimates, {title} (dashed: true)",
                mark_times=marks,
                ylabel="a_i (kg.m^2)",
            )
            paths.append(p)
        return paths

    def save(self, folder: str | os.PathLike) -> list[Path]:
        """Write ``results.json`` and the figures into ``folder`` (created if needed)."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        return [self.save_json(folder / "results.json"), *self.save_figures(folder)]

    def table(self) -> str:
        """Return the results as a text table (errors in deg, torques in N.m, a in kg.m^2)."""

        def pair(x: np.ndarray, fmt: str = "{:6.3f}") -> str:
            return " ".join(fmt.format(v) for v in x)

        mt, dur = self.config.motion_time, self.config.duration
        head = (
            f"{'scenario':<16} {'controller':<16} {f'max|e| 0-{mt:g}s':>14} "
            f"{f'max|e| {mt:g}-{dur:g}s':>14} {'|e| final':>14} {'peak |tau|':>12}"
        )
        lines = [
            f"MIT arm case study ({self.plant}); errors in deg per joint [j1 j2], "
            "torques in N.m",
            head,
            "-" * len(head),
        ]
        for scenario, runs in self.runs.items():
            for name, run in runs.items():
                lines.append(
                    f"{scenario:<16} {name:<16} {pair(run.max_error_deg):>14} "
                    f"{pair(run.max_error_deg_after):>14} {pair(run.final_error_deg):>14} "
                    f"{pair(run.peak_torque, '{:5.2f}'):>12}"
                )
        lines.append("")
        lines.append(
            "adaptive estimates at the end of each run vs the plant's true a (kg.m^2):"
        )
        for scenario, runs in self.runs.items():
            run = runs["adaptive"]
            lines.append(
                f"  {scenario:<16} a_hat = [{pair(run.a_hat_final, '{:7.4f}')}]   "
                f"a_true = [{pair(run.a_true, '{:7.4f}')}]"
            )
        lines.append("")
        lines.append("paper findings:")
        for name, ok in self.findings().items():
            lines.append(f"  [{'x' if ok else ' '}] {name}")
        return "\n".join(lines)


def _imperfections_dict(imp: Any) -> dict[str, Any]:
    """Return the settings of an ``Imperfections`` (its init fields) as JSON values."""
    return {
        f.name: None
        if getattr(imp, f.name) is None
        else np.asarray(getattr(imp, f.name)).tolist()
        for f in dataclasses.fields(imp)
        if f.init
    }


# --- the experiment ----------------------------------------------------------------------
def _simulate(
    plant: Any,
    controller: Any,
    trajectory: Any,
    config: CaseStudyConfig,
    q0: np.ndarray,
    callback: Callable[..., Any] | None,
) -> Any:
    from .simulation import simulate

    return simulate(
        plant,
        controller,
        trajectory,
        config.duration,
        control_rate=config.control_rate,
        plant_rate=config.plant_rate,
        imperfections=config.imperfections,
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
    from .control import AdaptiveController, ComputedTorqueController, PDController
    from .models.mit_arm import DRAWING_PARAMETERS, PaperArmModel
    from .trajectories import QuinticTrajectory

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
        controllers: Mapping[str, tuple[Any, np.ndarray]] = {
            "pd": (PDController(Kp=list(config.kp), Kd=config.kd), np.zeros(0)),
            "computed_torque": (
                ComputedTorqueController(controller_model, k1, k2, parameters=ct_parameters),
                np.asarray(ct_parameters, dtype=float),
            ),
            "adaptive": (
                AdaptiveController(
                    controller_model,
                    Lambda=list(config.Lambda),
                    Kd=config.adaptive_kd,
                    Gamma=config.Gamma,
                    a_hat0=a_hat0,
                ),
                None,
            ),
        }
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
        plant=_PLANTS[config.plant],
        wall_time=time.perf_counter() - started,
    )
