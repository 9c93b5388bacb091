"""Soak: hours of noise, quantization, friction and saturation (issue 9, not a test).

Runs (every imperfection on, the library's default robust adaptation unless named):

- ``mit_setpoint``: the MIT arm (the case study's closed-form plant: the paper's model
  with the URDF's true parameters) holding ``q = [45, 130] deg`` for 1 h, the paper's
  gains (``Lambda = diag(20, 15)``, ``K_D = 2``, ``Gamma = 0.2``, ``a_hat(0) = 0``) at
  200 Hz, ``Imperfections.mit_arm()`` (9 N.m saturation, 0.045 deg encoders, 0.01 rad/s
  tachometer noise, viscous and Coulomb friction, +-5 % gain errors);
- ``mit_setpoint_plain``: the same with the paper's plain law (the drift of issue 9);
- ``mit_periodic``: the same arm on ``q1 = 45 + 20 sin(2 pi 0.25 t)``, ``q2 = 130 + 20
  sin(2 pi 0.4 t + 1)`` deg for 1 h;
- ``panda_payload``: the Panda (fingers locked) carrying an unknown 2 kg payload on
  ``panda_link7``, adapting its 10 parameters from a 1 kg sphere prior (the gains of
  ``benchmarks/adaptation_laws.py``: ``Lambda = 10``, ``K_D = 2 Lambda H(q0)``), 1 kHz,
  two sinusoids per joint, for 10 min, with the URDF's effort limits as saturation,
  2^16-count encoders (9.6e-5 rad), 0.005 rad/s velocity noise, the MIT arm's friction
  levels (viscous 0.02 N.m.s/rad, Coulomb 0.05 N.m per joint: with ``K_D = 2 Lambda
  H(q0)`` the light wrist has ``K_D`` ~ 0.2 N.m.s/rad, and 0.3 N.m of Coulomb friction
  there costs 5-13 deg of tracking), +-2 % gain errors.

Printed per run: wall time, NaN count in the log, the share of samples at the torque
limit, the run's warnings, and for each tenth of the run the largest ``|a_hat|`` (and
relative to the largest ``|a_true|``) and the worst tracking error (deg); then the memory:
the process's resident-set growth per simulated second (psutil) and the log's own bytes
per simulated second (the log is preallocated, so both are linear in the duration).

Run: ``.venv/bin/python benchmarks/soak.py`` (about 30 minutes on a loaded 2-core machine;
``--scale 0.01`` for a 1 % version, ``--runs mit_setpoint,panda_payload`` to choose).
``tests/test_benchmarks_soak.py`` runs a shortened version.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from regressor_ctrl import (
    AdaptationOptions,
    AdaptiveController,
    Imperfections,
    QuinticTrajectory,
    RobotModel,
    SinusoidTrajectory,
    add_payload,
    payload_parameters,
    simulate,
)
from regressor_ctrl.exceptions import SimulationDivergedError

#: Simulated duration (s) of each run at ``--scale 1``.
DURATIONS = {
    "mit_setpoint": 3600.0,
    "mit_setpoint_plain": 3600.0,
    "mit_periodic": 3600.0,
    "panda_payload": 600.0,
}
PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@dataclass
class Setup:
    """One soak run's ingredients."""

    plant: Any
    controller: Any
    trajectory: Any
    imperfections: Imperfections
    control_rate: float
    plant_rate: float | None
    a_true: np.ndarray


def mit_arm(name: str) -> Setup:
    """The MIT-arm runs (see the module docstring)."""
    from regressor_ctrl.case_study.config import CaseStudyConfig
    from regressor_ctrl.case_study.runs import build_plant
    from regressor_ctrl.models.mit_arm import PaperArmModel

    plant, a_true = build_plant(CaseStudyConfig(plant="closed_form"))
    mode = "plain" if name.endswith("plain") else "robust"
    ctrl = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, options=AdaptationOptions.named(mode)
    )
    if name.startswith("mit_setpoint"):
        q = np.deg2rad([45.0, 130.0])
        traj: Any = QuinticTrajectory(q, q, 1.0)
    else:
        traj = SinusoidTrajectory(
            np.deg2rad([20.0, 20.0]), [[0.25], [0.4]], phases=[[0.0], [1.0]],
            offset=np.deg2rad([45.0, 130.0]),
        )  # fmt: skip
    return Setup(plant, ctrl, traj, Imperfections.mit_arm(), 200.0, None, a_true)


def panda() -> Setup:
    """The Panda payload run (see the module docstring)."""
    import pinocchio as pin

    model = RobotModel.from_example_robot_data("panda")
    plant = add_payload(
        model, "panda_link7", 2.0, com=(0.02, 0.0, 0.12), inertia=np.diag([0.01, 0.01, 0.005])
    )
    param = payload_parameters(model, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    prior = pin.Inertia.FromSphere(1.0, 0.3).toDynamicParameters()
    Gamma = np.array([20.0, 2.0, 2.0, 2.0] + [0.2] * 6)
    ctrl = AdaptiveController(
        param, 10.0, 2.0 * 10.0 * model.mass_matrix(PANDA_Q0), Gamma, a_hat0=prior
    )
    rng = np.random.default_rng(0)
    omegas = np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)])
    traj = SinusoidTrajectory(
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]), omegas / (2 * np.pi),
        offset=PANDA_Q0,
    )  # fmt: skip
    effort = np.asarray(model.pinocchio_model.effortLimit, dtype=float)[: model.nv]
    imp = Imperfections(
        torque_limit=effort,
        gain_error=np.array([0.02, -0.02, 0.02, -0.02, 0.02, -0.02, 0.02]),
        viscous=0.02,
        coulomb=0.05,
        encoder_resolution=2 * np.pi / 2**16,
        velocity_noise_std=0.005,
    )
    return Setup(plant, ctrl, traj, imp, 1000.0, 2000.0, np.asarray(a_true, dtype=float))


def build(name: str) -> Setup:
    """The setup of run ``name`` (a key of :data:`DURATIONS`)."""
    return panda() if name == "panda_payload" else mit_arm(name)


def _rss() -> float:
    try:
        import psutil
    except ImportError:  # pragma: no cover - psutil is a dev dependency
        return math.nan
    return float(psutil.Process().memory_info().rss)


def soak(name: str, duration: float) -> dict[str, Any]:
    """Run ``name`` for ``duration`` simulated seconds; return its figures."""
    s = build(name)
    rss0 = _rss()
    started = time.perf_counter()
    diverged = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            log = simulate(
                s.plant, s.controller, s.trajectory, duration,
                control_rate=s.control_rate, plant_rate=s.plant_rate,
                imperfections=s.imperfections, q0=s.trajectory(0.0)[0],
                v0=s.trajectory(0.0)[1], seed=0,
            )  # fmt: skip
        except SimulationDivergedError as exc:
            diverged = f"diverged at t = {exc.time:.1f} s ({exc})"  # type: ignore[attr-defined]
            log = exc.log  # type: ignore[attr-defined]
    wall = time.perf_counter() - started
    rss1 = _rss()
    arrays = [log.q, log.v, log.q_meas, log.v_meas, log.tau_cmd, log.tau_applied, log.a_hat]
    nans = int(sum(np.isnan(a).sum() for a in arrays if a is not None))
    err = np.rad2deg(np.abs(log.q - log.q_d)).max(axis=1)
    amax = np.abs(log.a_hat).max(axis=1)
    scale = float(np.abs(s.a_true).max())
    deciles = []
    edges = np.linspace(0, len(log.t), 11).astype(int)
    for k in range(10):
        sl = slice(edges[k], max(edges[k + 1], edges[k] + 1))
        deciles.append(
            {
                "t_end": float(log.t[sl][-1]),
                "max_abs_a_hat": float(amax[sl].max()),
                "growth": float(amax[sl].max() / scale),
                "worst_error_deg": float(err[sl].max()),
            }
        )
    log_bytes = sum(
        a.nbytes for a in [*arrays, log.t, log.q_d, log.v_d, log.a_d, log.s] if a is not None
    ) + sum(a.nbytes for a in log.extras.values())
    sim_time = float(log.t[-1]) if len(log.t) > 1 else duration
    sat = log.extras.get("saturated")
    return {
        "run": name,
        "duration": duration,
        "simulated": sim_time,
        "wall_s": wall,
        "diverged": diverged,
        "nan_count": nans,
        "saturated_share": float(sat.any(axis=1).mean()) if sat is not None else 0.0,
        "dead_zone": float(getattr(s.controller, "dead_zone", 0.0)),
        "deciles": deciles,
        "final_a_hat": log.a_hat[-1].tolist(),
        "a_true": s.a_true.tolist(),
        "rss_bytes_per_sim_s": (rss1 - rss0) / sim_time,
        "log_bytes_per_sim_s": log_bytes / sim_time,
        "warnings": [" ".join(str(w.message).split())[:160] for w in caught],
    }


def report(fig: dict[str, Any]) -> str:
    """Return the figures of one run as text."""
    lines = [
        f"== {fig['run']}: {fig['simulated']:.0f} s simulated in {fig['wall_s']:.0f} s wall"
        + (f"; {fig['diverged']}" if fig["diverged"] else ""),
        f"   NaN in the log: {fig['nan_count']}; samples at the torque limit: "
        f"{100 * fig['saturated_share']:.2f} %; dead zone {fig['dead_zone']:.4g} rad/s",
        f"   memory: {fig['rss_bytes_per_sim_s'] / 1e3:.1f} kB RSS and "
        f"{fig['log_bytes_per_sim_s'] / 1e3:.1f} kB of log per simulated second",
        "   tenth   until (s)   max |a_hat|   x max|a_true|   worst |e| (deg)",
    ]
    for k, d in enumerate(fig["deciles"], 1):
        lines.append(
            f"   {k:>5}   {d['t_end']:>9.0f}   {d['max_abs_a_hat']:>11.4g}   "
            f"{d['growth']:>13.3g}   {d['worst_error_deg']:>15.4g}"
        )
    lines += [f"   warning: {w}" for w in fig["warnings"]]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=1.0, help="fraction of each duration")
    parser.add_argument("--runs", default=",".join(DURATIONS), help="comma-separated runs")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)
    figures = []
    for name in args.runs.split(","):
        fig = soak(name, DURATIONS[name] * args.scale)
        print(report(fig), flush=True)
        figures.append(fig)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(figures, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
