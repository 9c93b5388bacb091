"""Results of the case study: :class:`RunResult` per run, :class:`CaseStudyResults`.

:class:`CaseStudyResults` evaluates the paper's findings and writes the table,
``results.json`` and the figures.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .config import _LOAD_LINK, CaseStudyConfig, computed_torque_gains

__all__ = ["CaseStudyResults", "RunResult"]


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

    def to_dict(self, motion_time: float = 0.5) -> dict[str, Any]:
        """JSON-ready dictionary (lists of floats; the keys of issue 5 plus a few more).

        The regulation-phase key names its window by the ``motion_time`` (s) it starts
        at: ``"max_error_deg_after_0.5s"`` for the default run (the documented schema),
        ``"max_error_deg_after_0.4s"`` for ``motion_time=0.4``.
        """
        return {
            "max_error_deg": self.max_error_deg.tolist(),
            f"max_error_deg_after_{motion_time:g}s": self.max_error_deg_after.tolist(),
            "final_error_deg": self.final_error_deg.tolist(),
            "a_hat_final": self.a_hat_final.tolist(),
            "a_true": self.a_true.tolist(),
            "error_end_of_motion_deg": self.error_end_of_motion_deg.tolist(),
            "rms_error_deg": self.rms_error_deg.tolist(),
            "peak_torque_Nm": self.peak_torque.tolist(),
            "saturated_fraction": self.saturated_fraction.tolist(),
            "settling_time_1deg_s": self.settling_time.tolist(),
        }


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

    @property
    def plant_rate_used(self) -> float:
        """The plant's integration rate of the runs (Hz): the config's, or the rule's."""
        if self.config.plant == "mujoco" or self.config.plant_rate is not None:
            return float(_plant_rate(self.config))
        run = next(iter(next(iter(self.runs.values())).values()))
        return float(run.log.plant_rate)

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
        from ..models.mit_arm import DRAWING_PARAMETERS

        c = self.config
        k1, k2 = computed_torque_gains(c, DRAWING_PARAMETERS)
        return {
            "scenarios": {
                s: {k: run.to_dict(c.motion_time) for k, run in runs.items()}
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
                "plant_rate_hz": self.plant_rate_used,
                "frictionloss_nm": c.frictionloss,
                "stiction": c.stiction,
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
            "windows_s": {
                "max_error_deg": [0.0, c.motion_time],
                f"max_error_deg_after_{c.motion_time:g}s": [c.motion_time, c.duration],
                "error_end_of_motion_deg": c.motion_time,
            },
            "wall_time_s": self.wall_time,
        }

    def save_json(self, path: str | os.PathLike) -> Path:
        """Write :meth:`to_dict` as JSON to ``path``; return the path."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        return path

    def save_figures(self, folder: str | os.PathLike) -> list[Path]:
        """Write the figures (errors, estimates, torques per scenario) as PNG files."""
        from ..plotting import plot_parameter_estimates, plot_torques, plot_tracking_errors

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


def _plant_rate(config: CaseStudyConfig) -> float:
    """Integration rate (Hz): the config's (not None), or MuJoCo's own for its plant."""
    if config.plant == "mujoco":
        from ..simulation.mujoco_plant import DEFAULT_TIMESTEP

        return 1.0 / DEFAULT_TIMESTEP
    assert config.plant_rate is not None  # the caller (plant_rate_used) checked it
    return config.plant_rate


def _imperfections_dict(imp: Any) -> dict[str, Any]:
    """Return the settings of an ``Imperfections`` (its init fields) as JSON values."""
    return {
        f.name: None
        if getattr(imp, f.name) is None
        else np.asarray(getattr(imp, f.name)).tolist()
        for f in dataclasses.fields(imp)
        if f.init
    }
