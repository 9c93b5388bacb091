"""What a finished run says about itself: saturation and estimate growth.

A run can "complete" while it is failing: estimates winding up against a saturated
actuator, or drifting under noise or delay, do not stop the simulator. Two flags, read
from the log (``docs/robust_adaptation.md``):

- **saturation**: ``saturated[k, i] = |tau_applied[k, i]| >= torque_limit_i`` (the
  actuator clipped joint ``i`` at sample ``k``); the share of samples with any joint
  clipped is compared with ``saturation_share`` (default :data:`SATURATION_SHARE`);
- **estimate growth**: ``growth[k] = max_i |a_hat[k, i]| / scale`` with ``scale`` the
  largest ``|a_true_i|`` when the log knows the true parameters, else the largest
  ``|a_hat[0, i]|`` (nothing to compare with when both are zero); its maximum is
  compared with ``growth_bound`` (default :data:`GROWTH_BOUND`).

:func:`~regressor_ctrl.simulation.simulate` stores both flags in the log's ``extras``
(``"saturated"``, shape ``(N, nv)``, bool; ``"estimate_growth"``, shape ``(N,)``) and
emits :class:`~regressor_ctrl.exceptions.SaturationWarning` /
:class:`~regressor_ctrl.exceptions.EstimateGrowthWarning` for the bounds exceeded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._warn import warn_user
from ..exceptions import EstimateGrowthWarning, RegressorCtrlWarning, SaturationWarning

if TYPE_CHECKING:
    from .log import SimulationLog

__all__ = [
    "GROWTH_BOUND",
    "SATURATION_SHARE",
    "Diagnostic",
    "diagnose",
    "estimate_growth",
    "estimate_scale",
    "saturated_samples",
    "warn_diagnostics",
]

#: Share of the samples at the torque limit above which a run is flagged (5 %): a short
#: burst at a start or a reversal stays below; an actuator too weak for the task does not.
SATURATION_SHARE: float = 0.05
#: Growth of the estimates, relative to their scale, above which a run is flagged (10x):
#: learning moves estimates by a fraction of their scale (the case study: at most 1.6x);
#: the failures of issue 9 reach 118x (saturation), 2200x (delay), 3800x (noise drift).
GROWTH_BOUND: float = 10.0


@dataclass(frozen=True)
class Diagnostic:
    """One flag raised by :func:`diagnose`.

    Attributes
    ----------
    kind : {"saturation", "estimate_growth"}
    message : str
        One line, for the command line and the warning.
    value : float
        The measured share (saturation) or growth.
    bound : float
        The bound it exceeded.
    time : float
        First time (s) the condition held.
    joints : tuple of int
        Joints concerned (clipped joints; empty for the growth).
    """

    kind: str
    message: str
    value: float
    bound: float
    time: float
    joints: tuple[int, ...] = ()

    def warning(self) -> RegressorCtrlWarning:
        """Return the :class:`~regressor_ctrl.exceptions.RegressorCtrlWarning` to emit."""
        if self.kind == "saturation":
            return SaturationWarning(self.message, self.value, self.joints)
        return EstimateGrowthWarning(self.message, self.value, self.time)


def saturated_samples(tau_applied: np.ndarray, torque_limit: np.ndarray) -> np.ndarray:
    """``|tau_applied| >= torque_limit`` per sample and joint, shape ``(N, nv)`` (bool)."""
    return np.abs(np.asarray(tau_applied)) >= np.asarray(torque_limit)


def estimate_scale(a_hat: np.ndarray, a_true: np.ndarray | None) -> float | None:
    """``max |a_true|``, else ``max |a_hat(0)|``; ``None`` when both are zero or absent."""
    for ref in (a_true, a_hat[0] if len(a_hat) else None):
        if ref is not None and np.size(ref):
            scale = float(np.max(np.abs(ref)))
            if scale > 0 and np.isfinite(scale):
                return scale
    return None


def estimate_growth(a_hat: np.ndarray, a_true: np.ndarray | None = None) -> np.ndarray | None:
    """``max_i |a_hat[k, i]| / scale`` per sample, shape ``(N,)`` (``None``: no scale)."""
    a_hat = np.asarray(a_hat, dtype=np.float64)
    scale = estimate_scale(a_hat, a_true)
    if scale is None or a_hat.ndim != 2 or a_hat.shape[1] == 0:
        return None
    out: np.ndarray = np.max(np.abs(a_hat), axis=1) / scale
    return out


def diagnose(
    log: SimulationLog,
    *,
    saturation_share: float = SATURATION_SHARE,
    growth_bound: float = GROWTH_BOUND,
    robust: bool | None = None,
) -> list[Diagnostic]:
    """Return the flags the log raises (its ``extras["saturated"]`` and the estimates).

    Parameters
    ----------
    log : SimulationLog
        A run of :func:`~regressor_ctrl.simulation.simulate` (``extras["saturated"]`` is
        there when the imperfections had a torque limit).
    saturation_share : float
        Flag when more than this share of the samples (0..1) has a joint clipped.
    growth_bound : float
        Flag when ``max_i |a_hat_i| / scale`` exceeds this (see the module docstring).
    robust : bool, optional
        Whether the run's adaptation had the robust rules on
        (:attr:`~regressor_ctrl.control.AdaptationOptions.robust`; ``simulate`` passes its
        controller's): the growth flag's advice then names what is left (a loop delay,
        noise above the declared level, bounds) instead of the robust law. ``None``:
        unknown, both.
    """
    out: list[Diagnostic] = []
    t = np.asarray(log.t)
    sat = log.extras.get("saturated")
    if sat is not None and len(sat):
        rows = np.any(sat, axis=1)
        share = float(np.mean(rows))
        if share > saturation_share:
            joints = tuple(int(j) for j in np.flatnonzero(np.any(sat, axis=0)))
            names = log.joint_names
            labels = [names[j] if names else f"joint {j + 1}" for j in joints]
            out.append(
                Diagnostic(
                    "saturation",
                    f"the torque limit was active in {100 * share:.1f} % of the samples "
                    f"(above {100 * saturation_share:g} %; {', '.join(labels)}): the "
                    "actuators cannot follow this motion; slow it down (e.g. "
                    "TimeScaledTrajectory) or lower the gains",
                    share,
                    saturation_share,
                    float(t[int(np.argmax(rows))]),
                    joints,
                )
            )
    growth = log.extras.get("estimate_growth")
    if growth is None and log.a_hat is not None:
        growth = estimate_growth(log.a_hat, log.a_true)
    if growth is not None and len(growth):
        top = float(np.max(growth))
        if top > growth_bound:
            first = float(t[int(np.argmax(growth > growth_bound))])
            ref = "true values" if log.a_true is not None else "initial estimates"
            out.append(
                Diagnostic(
                    "estimate_growth",
                    f"the parameter estimates grew to {top:.3g}x the scale of their "
                    f"{ref} (above {growth_bound:g}x, first at t = {first:.3g} s): "
                    + _growth_advice(robust),
                    top,
                    growth_bound,
                    first,
                )
            )
    return out


def _growth_advice(robust: bool | None) -> str:
    """Advise on estimates that grew, knowing whether the robust rules were on."""
    delay = "with a loop delay lower Lambda and K_D or shorten the delay"
    if robust:
        return (
            "the robust rules were on (dead zone, no update on clipped joints), so the "
            f"loop itself is the suspect: {delay}; if the noise exceeds the declared level, "
            "declare the measured one (declare_imperfections); AdaptationOptions(bounds=...) "
            "keeps the estimates in a box"
        )
    law = "this run adapted with the plain law: " if robust is False else ""
    return (
        f"the adaptation winds up or drifts; {law}under saturation or noise use the robust "
        f"law (AdaptationOptions(), --adaptation robust); {delay}"
    )


def warn_diagnostics(diagnostics: list[Diagnostic]) -> None:
    """Emit each diagnostic as its :class:`~regressor_ctrl.exceptions.RegressorCtrlWarning`."""
    for d in diagnostics:
        warn_user(d.warning())
